r"""The arm's NCS polynomial plan as arithmetic both paths run, and its use by a chained law.

:func:`ncs_plan` is :meth:`nhmm.control.ncs_polynomial.NCSPolynomial.reference` of the arm
(open loop: ζr on the *nominal* path, not at the measured state), reading the numbers of
:meth:`~nhmm.control.ncs_polynomial.NCSPolynomial.compiled` from an offset of ``p``: the
``ncs_arm`` kernel of :mod:`nhmm.control.kernels` and the correcting law's first phase
(:mod:`nhmm.control.ncs_correcting`) both run it.

A chained law of :mod:`nhmm.control.law_kernels` gives inputs (u1, u2) that the table maps
to ζr at the *measured* q. :func:`open_loop_u` and :func:`open_loop_du` are the inputs and
rates that map back to the plan's nominal (ζr, ζ̇r) there (the chart's maps inverted at q,
which they rebuild from the chained state x): the plan's numbers, to rounding.
"""

from __future__ import annotations

import math

import numpy as np

from nhmm.compiled import jitable
from nhmm.kinematics.chart_kernels import (
    HEAD,
    in_arm_chart,
    inputs_from_zeta,
    qdot,
    zeta_from_inputs,
    zeta_from_inputs_dot,
)


@jitable
def ncs_plan(p: np.ndarray, o: int, t: float) -> tuple:
    """(ok, ζr1, ζr2, ζ̇r1, ζ̇r2) of the arm's NCS plan at t; its numbers from ``p[o]``: T,
    smooth, b0, a2, a3, z*(4), nc, c(nc), then 4 polynomials (degree + 1, coefficients low
    to high). ok False (and zeros): the nominal path is off the arm's chart.
    """
    T, smooth, b0, a2, a3 = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4]
    nc = int(p[o + 9])
    # the clock (s, ṡ, s̈)
    if smooth:
        tau = min(max(t / T, 0.0), 1.0)
        t2 = tau * tau
        s = T * t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2)
        sd = 30.0 * t2 * (1.0 - tau) ** 2
        sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / T
    else:
        s, sd, sdd = min(max(t, 0.0), T), 1.0, 0.0
    # inputs w, ẇ
    if 0.0 <= t < T:
        w2 = 0.0
        w2d = 0.0
        tp = 1.0
        for j in range(nc):
            w2 += p[o + 10 + j] * tp
            if j + 1 < nc:
                w2d += (j + 1) * p[o + 11 + j] * tp
            tp *= s
        if smooth:
            w0, w1, wd0, wd1 = sd * b0, sd * w2, sdd * b0, sdd * w2 + sd * sd * w2d
        else:
            w0, w1, wd0, wd1 = b0, w2, 0.0, w2d
    else:
        w0 = w1 = wd0 = wd1 = 0.0
    # the nominal chained state (Horner), unshifted, to joints
    x = np.empty(4)
    at = o + 10 + nc
    for i in range(4):
        m = int(p[at])
        acc = 0.0
        for j in range(m - 1, -1, -1):
            acc = acc * s + p[at + 1 + j]
        x[i] = acc
        at += 1 + m
    x1 = x[0]
    z = np.empty(4)
    z[0] = x1 + p[o + 5]
    for i in range(1, 4):
        acc = x[i]
        for j in range(1, i + 1):
            # z_target[j] x1^(i-j) / (i-j)!
            k = i - j
            f = 1.0
            for m in range(2, k + 1):
                f *= m
            acc += p[o + 5 + j] * x1**k / f
        z[i] = acc
    th2 = math.atan(z[2] / a3)
    th1 = math.atan(z[1] * math.cos(th2) ** 3 / (a2 * a3))
    if not in_arm_chart(th1, th2):
        return False, 0.0, 0.0, 0.0, 0.0
    c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
    # η from ν (ncs_arm.eta_from_nu)
    e2 = w0 / (c1 * c2)
    e1 = c1**2 * c2**3 * w1 / (a2 * a3) - 3 * a2 * c1 * s1**2 * s2 * e2 / c2
    # q̇ along ζr (ArmChart.qdot), then η̇ (ncs_arm.eta_from_nu_dot)
    t1d, t2d = e1, a2 * s1 * e2
    e2d = wd0 / (c1 * c2) + e2 * (s1 / c1 * t1d + s2 / c2 * t2d)
    A = c1**2 * c2**3 / (a2 * a3)
    Ad = (-2 * c1 * s1 * c2**3 * t1d - 3 * c1**2 * c2**2 * s2 * t2d) / (a2 * a3)
    B = 3 * a2 * c1 * s1**2 * s2 / c2
    Bd = 3 * a2 * ((2 * s1 * c1**2 - s1**3) * s2 / c2 * t1d + c1 * s1**2 / c2**2 * t2d)
    return True, e1, e2, Ad * w1 + A * wd1 - Bd * e2 - B * e2d, e2d


@jitable
def arm_q(p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The arm configuration (θ1, θ2, θ3, φ) of its shifted chained state x on the chart of
    ``p`` (:func:`~nhmm.kinematics.chart_kernels.to_chained` inverted: q to rounding).
    """
    a2, a3 = p[HEAD], p[HEAD + 1]
    zt1, zt2, zt3 = p[HEAD + 3], p[HEAD + 4], p[HEAD + 5]
    x1 = x[0]
    z2 = x[1] + zt1
    z3 = x[2] + zt1 * x1 + zt2
    z4 = x[3] + zt1 * x1**2 / 2.0 + zt2 * x1 + zt3
    q = np.empty(4)
    q[1] = math.atan(z3 / a3)
    q[0] = math.atan(z2 * math.cos(q[1]) ** 3 / (a2 * a3))
    q[2], q[3] = z4, x1 + p[HEAD + 2]
    return q


@jitable
def open_loop_u(p: np.ndarray, o: int, t: float, x: np.ndarray) -> tuple:
    """Inputs (u1, u2) at the state x that the table maps to the plan's ζr (module doc);
    NaN where the plan's path is off the chart (the run stops on the NaN state it makes).
    """
    ok, z1, z2, _, _ = ncs_plan(p, o, t)
    if not ok:
        return math.nan, math.nan
    za = np.empty(2)
    za[0], za[1] = z1, z2
    return inputs_from_zeta(p, arm_q(p, x), x, za)


@jitable
def open_loop_du(p: np.ndarray, o: int, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """Rates (u̇1, u̇2) along ẋ = ``xd`` that the table maps to the plan's ζ̇r (module doc):
    the map's rate is Ż(q, q̇) u + Z(q) u̇, so u̇ = Z(q)⁻¹ (ζ̇r − Ż u), q̇ of the ζ that ẋ is.
    """
    ok, z1, z2, d1, d2 = ncs_plan(p, o, t)
    if not ok:
        return math.nan, math.nan
    q = arm_q(p, x)
    za = np.empty(2)
    za[0], za[1] = z1, z2
    u1, u2 = inputs_from_zeta(p, q, x, za)
    a1, a2 = zeta_from_inputs(p, q, x, xd[0], xd[1])
    qd = np.empty(4)
    qdot(p, q, a1, a2, qd)
    r1, r2 = zeta_from_inputs_dot(p, q, x, qd, (u1, u2), (0.0, 0.0))
    za[0], za[1] = d1 - r1, d2 - r2
    return inputs_from_zeta(p, q, x, za)
