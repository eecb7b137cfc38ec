r"""Kinematic laws as numba kernels: the compiled path of :class:`RobotController.reference`.

A part controller that can be compiled says so with ``compiled() -> (kind, params)``
(a law number below and its numbers packed in one float array); when both parts can,
the robot's (ζr, ζ̇r) comes from one call of :func:`robot_reference`. The kernels repeat
the reference code's arithmetic (:mod:`.tracking`, :mod:`.ncs_polynomial`,
:mod:`nhmm.kinematics.ncs_arm`, :mod:`nhmm.kinematics.chained`); they do not raise: a
state outside the arm's chart returns ``CHART`` and the caller asks the reference code,
which raises its :class:`~nhmm.errors.ChartError` with the values. Held to the reference
at 1e-12 by ``tests/test_compiled.py``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from nhmm.compiled import register_jitables
from nhmm.control import law_kernels
from nhmm.control.law_numbers import CIRCLE, HOLD, NCS_ARM

register_jitables()  # the laws' arithmetic (nhmm.control.law_kernels), before any compiles

# The law numbers (nhmm.control.law_numbers): HOLD ζr = 0; CIRCLE tracking (tracking.py);
# NCS_ARM the NCS polynomial plan of the arm (ncs_polynomial.py on an ArmChart); from
# law_kernels.FIRST the chained laws of law_kernels's table.
OK, CHART = 0, 1

# circle params: center x, y, radius, speed, phase, clockwise, kx, ky, ktheta
# NCS arm params: T, smooth, b0, a2, a3, z_target[4], nc, c[nc], then 4 polynomials:
#   degree + 1, coefficients (low to high)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")
_PI = math.pi
_TWO_PI = 2 * math.pi


@_jit
def _wrap(a):  # pragma: no cover - compiled
    a = (a + _PI) % _TWO_PI - _PI
    return _PI if a == -_PI else a


@_jit
def circle(t, q, zeta, has_zeta, p, zr, zrd):  # pragma: no cover - compiled
    """:meth:`.tracking.CircleTracking.reference` (q = (x, y, θ))."""
    cx, cy, r, vr, phase, cw, kx, ky, kth = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]
    w_r = vr / r
    om_r = -w_r if cw else w_r
    a = phase + om_r * t
    if cw:
        xr, yr = cx + r * math.sin(-a), cy + r * math.cos(a)
    else:
        xr, yr = cx + r * math.sin(a), cy - r * math.cos(a)
    # the reference pose in the robot's frame (geometry.PoseFrame.relative)
    c, s = math.cos(q[2]), math.sin(q[2])
    dx, dy = xr - q[0], yr - q[1]
    ex, ey = c * dx + s * dy, -s * dx + c * dy
    eth = _wrap(a - q[2])
    zr0 = vr * math.cos(eth) + kx * ex
    zr1 = om_r + vr * (ky * ey + kth * math.sin(eth))
    zr[0], zr[1] = zr0, zr1
    v, w = (zeta[0], zeta[1]) if has_zeta else (zr0, zr1)
    exd = w * ey - v + vr * math.cos(eth)
    eyd = -w * ex + vr * math.sin(eth)
    ethd = om_r - w
    zrd[0] = -vr * math.sin(eth) * ethd + kx * exd
    zrd[1] = vr * (ky * eyd + kth * math.cos(eth) * ethd)


@_jit
def _in_chart(t1, t2):  # pragma: no cover - compiled
    h = 0.5 * _PI
    return -h < t1 < h and -h < t2 < h


@_jit
def ncs_arm(t, p, zr, zrd):  # pragma: no cover - compiled
    """:meth:`.ncs_polynomial.NCSPolynomial.reference` of the arm; CHART off the chart."""
    T, smooth, b0, a2, a3 = p[0], p[1], p[2], p[3], p[4]
    zt = p[5:9]
    nc = int(p[9])
    c = p[10 : 10 + nc]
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
            w2 += c[j] * tp
            if j + 1 < nc:
                w2d += (j + 1) * c[j + 1] * tp
            tp *= s
        if smooth:
            w0, w1, wd0, wd1 = sd * b0, sd * w2, sdd * b0, sdd * w2 + sd * sd * w2d
        else:
            w0, w1, wd0, wd1 = b0, w2, 0.0, w2d
    else:
        w0 = w1 = wd0 = wd1 = 0.0
    # the nominal chained state (Horner), unshifted, to joints
    x = np.empty(4)
    at = 10 + nc
    for i in range(4):
        m = int(p[at])
        acc = 0.0
        for j in range(m - 1, -1, -1):
            acc = acc * s + p[at + 1 + j]
        x[i] = acc
        at += 1 + m
    x1 = x[0]
    z = np.empty(4)
    z[0] = x1 + zt[0]
    for i in range(1, 4):
        acc = x[i]
        for j in range(1, i + 1):
            # z_target[j] x1^(i-j) / (i-j)!
            k = i - j
            f = 1.0
            for m in range(2, k + 1):
                f *= m
            acc += zt[j] * x1**k / f
        z[i] = acc
    th2 = math.atan(z[2] / a3)
    th1 = math.atan(z[1] * math.cos(th2) ** 3 / (a2 * a3))
    if not _in_chart(th1, th2):
        return CHART
    c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
    # η from ν (ncs_arm.eta_from_nu)
    e2 = w0 / (c1 * c2)
    e1 = c1**2 * c2**3 * w1 / (a2 * a3) - 3 * a2 * c1 * s1**2 * s2 * e2 / c2
    zr[0], zr[1] = e1, e2
    # q̇ along ζr (ArmChart.qdot), then η̇ (ncs_arm.eta_from_nu_dot)
    t1d, t2d = e1, a2 * s1 * e2
    e2d = wd0 / (c1 * c2) + e2 * (s1 / c1 * t1d + s2 / c2 * t2d)
    A = c1**2 * c2**3 / (a2 * a3)
    Ad = (-2 * c1 * s1 * c2**3 * t1d - 3 * c1**2 * c2**2 * s2 * t2d) / (a2 * a3)
    B = 3 * a2 * c1 * s1**2 * s2 / c2
    Bd = 3 * a2 * ((2 * s1 * c1**2 - s1**3) * s2 / c2 * t1d + c1 * s1**2 / c2**2 * t2d)
    zrd[0] = Ad * w1 + A * wd1 - Bd * e2 - B * e2d
    zrd[1] = e2d
    return OK


@_jit
def part_reference(kind, p, t, q, zeta, has_zeta, zr, zrd):  # pragma: no cover - compiled
    """One part's compiled law ``kind`` (parameters ``p``): its (ζr, ζ̇r) into ``zr``,
    ``zrd``; returns OK, or nonzero if the state is off the part's chart.
    """
    if kind == CIRCLE:
        circle(t, q, zeta, has_zeta, p, zr, zrd)
        return OK
    if kind == NCS_ARM:
        return ncs_arm(t, p, zr, zrd)
    if kind >= law_kernels.FIRST:
        return law_kernels.part_reference(kind, p, t, q, zeta, has_zeta, zr, zrd)
    zr[:] = 0.0
    zrd[:] = 0.0
    return OK


@_jit
def robot_reference(kp, pp, ka, pa, t, q, zeta, has_zeta, zr, zrd):  # pragma: no cover
    """(ζr, ζ̇r) of the robot (4,) into zr, zrd: the platform's law ``kp`` (params ``pp``) on
    q[0:3], ζ[0:2], the arm's ``ka`` on q[3:8], ζ[2:4]; OK or CHART.
    """
    r = part_reference(kp, pp, t, q[0:3], zeta[0:2], has_zeta, zr[0:2], zrd[0:2])
    if r != OK:
        return r
    return part_reference(ka, pa, t, q[3:8], zeta[2:4], has_zeta, zr[2:4], zrd[2:4])


@_jit
def robot_at_step(kp, pp, ka, pa, t, q):  # pragma: no cover - compiled
    """The parts' re-planning before a control step (:func:`.law_kernels.part_at_step`)
    at the measured q (8,): the larger outcome of the two (SAME, CHANGED or PLAN).
    """
    code = law_kernels.SAME
    if kp >= law_kernels.FIRST:
        code = max(code, law_kernels.part_at_step(kp, pp, t, q[0:3]))
    if ka >= law_kernels.FIRST:
        code = max(code, law_kernels.part_at_step(ka, pa, t, q[3:8]))
    return code


part_law = _jit(law_kernels.part_reference)
"""One part's chained law (:func:`.law_kernels.part_reference`), compiled, for a law object's
call from Python."""
part_law_at_step = _jit(law_kernels.part_at_step)
"""One part's re-planning (:func:`.law_kernels.part_at_step`), compiled, for Python."""


def warm() -> None:
    """Compile the composite kernel (or load it from numba's cache): a numba that cannot
    compile here fails at load, not in the middle of a run.
    """
    z = np.zeros(4)
    robot_reference(HOLD, z, HOLD, z, 0.0, np.zeros(8), z, False, np.zeros(4), np.zeros(4))
