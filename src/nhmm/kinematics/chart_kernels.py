r"""The parts' chained charts as arithmetic both paths run (:func:`nhmm.compiled.jitable`).

A compiled chained law (:mod:`nhmm.control.law_kernels`) reads its chart from the head
of its parameter array ``p``: ``p[0]`` the chart (:data:`PLATFORM_CHART`,
:data:`ARM_CHART`), ``p[1]`` the number of chained states n, ``p[2]`` where the law's own
numbers begin, ``p[3]``, ``p[4]`` the instant of the law's last re-planning check and its
outcome (:func:`nhmm.control.law_kernels.part_at_step`), and from ``p[5]`` the chart's
numbers (:func:`chart_head`):

- platform: the target pose (x, y, θ) and its cos θ, sin θ
  (:class:`~nhmm.kinematics.unicycle.PlatformChart`);
- arm: the gear ratios a2, a3 and the target's chained coordinates z* (4)
  (:class:`~nhmm.kinematics.ncs_arm.ArmChart`).

The functions repeat the charts' scalar arithmetic operation for operation. The chart
classes stay as they are because they serve what these cannot: arrays of states
(``xp=numpy``: batches and the metrics of logged runs) and complex numbers (a user's law
differentiated by complex step); ``tests/test_compiled.py`` holds the two to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np

from nhmm.compiled import jitable

PLATFORM_CHART, ARM_CHART = 0.0, 1.0
"""The chart numbers ``p[0]``."""
AT_T, AT_CODE = 3, 4
"""Where ``p`` holds the last re-planning check's instant [s] and its outcome."""
HEAD = 5
"""Where a chart's numbers begin in ``p``."""


def chart_head(chart: object) -> np.ndarray:
    """``p[0 : 5 + k]`` of a law on ``chart`` (a PlatformChart or an ArmChart): the chart
    number, n, the law's offset (5 + k), no check yet (NaN, 0) and the chart's k numbers
    (module doc).

    Raises:
        TypeError: ``chart`` is neither chart.
    """
    from nhmm.kinematics.ncs_arm import ArmChart
    from nhmm.kinematics.unicycle import PlatformChart

    if isinstance(chart, PlatformChart):
        x, y, th = chart.target
        nums = [x, y, th, chart.frame.c, chart.frame.s]
        kind = PLATFORM_CHART
    elif isinstance(chart, ArmChart):
        nums = [chart.ratios.a2, chart.ratios.a3, *chart.z_target]
        kind = ARM_CHART
    else:
        raise TypeError(f"no compiled chart for {type(chart).__name__}")
    return np.array([kind, chart.n, HEAD + len(nums), np.nan, 0.0, *nums], dtype=float)


@jitable
def in_arm_chart(t1: float, t2: float) -> bool:
    """Whether θ1, θ2 are inside the arm's chart (|θ| < π/2)."""
    h = 0.5 * math.pi
    return -h < t1 < h and -h < t2 < h


@jitable
def platform_relative(p: np.ndarray, q: np.ndarray) -> tuple:
    """The platform pose q (3,) in the target's frame of ``p``'s head: (x_r, y_r, θ_r)
    [m, m, rad], θ not wrapped (:meth:`nhmm.geometry.PoseFrame.relative`).
    """
    ct, st = p[HEAD + 3], p[HEAD + 4]
    dx, dy = q[0] - p[HEAD], q[1] - p[HEAD + 1]
    return ct * dx + st * dy, -st * dx + ct * dy, q[2] - p[HEAD + 2]


@jitable
def platform_from_chained(x: np.ndarray) -> tuple:
    """The inverse of :func:`to_chained` on the platform: (x_r, y_r, θ_r) of chained x (3,),
    the pose in the target's frame (equal to :func:`platform_relative` up to rounding: a
    rotation by θ_r and back, a few ulp of the distance).
    """
    c, s = math.cos(x[0]), math.sin(x[0])
    return -(x[1] * c + x[2] * s), -x[1] * s + x[2] * c, x[0]


@jitable
def to_chained(p: np.ndarray, q: np.ndarray, x: np.ndarray) -> bool:
    """The part's chained state at q into ``x`` (n,); False off the arm's chart."""
    if p[0] == PLATFORM_CHART:
        xr, yr, thr = platform_relative(p, q)
        c, s = math.cos(thr), math.sin(thr)
        x[0], x[1], x[2] = thr, -xr * c - yr * s, -xr * s + yr * c
        return True
    if not in_arm_chart(q[0], q[1]):
        return False
    a2, a3 = p[HEAD], p[HEAD + 1]
    c2 = math.cos(q[1])
    z1, z2, z3, z4 = q[3], a2 * a3 * math.tan(q[0]) / c2**3, a3 * math.tan(q[1]), q[2]
    # shift_to_target: x_i = z_i − Σ_j z*_j x1^(i−j) / (i−j)!
    zt = p[HEAD + 2 : HEAD + 6]
    x1 = z1 - zt[0]
    x[0] = x1
    x[1] = z2 - zt[1]
    x[2] = z3 - zt[1] * x1 - zt[2]
    x[3] = z4 - zt[1] * x1**2 / 2.0 - zt[2] * x1 - zt[3]
    return True


@jitable
def inputs_from_zeta(p: np.ndarray, q: np.ndarray, x: np.ndarray, zeta: np.ndarray) -> tuple:
    """Chained inputs (u1, u2) of the part velocities ζ at q (x: its chained state)."""
    if p[0] == PLATFORM_CHART:
        v, w = zeta[0], zeta[1]
        return w, -v - w * x[2]
    a2, a3 = p[HEAD], p[HEAD + 1]
    c1, s1, c2, s2 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    e1, e2 = zeta[0], zeta[1]
    nu1 = c1 * c2 * e2
    nu2 = a2 * a3 * (e1 / (c1**2 * c2**3) + 3 * a2 * s1**2 * s2 * e2 / (c1 * c2**4))
    return nu1, nu2


@jitable
def zeta_from_inputs(p: np.ndarray, q: np.ndarray, x: np.ndarray, u1: float, u2: float) -> tuple:
    """The part velocities ζ that give the chained inputs (u1, u2) at q."""
    if p[0] == PLATFORM_CHART:
        return -u2 - u1 * x[2], u1
    a2, a3 = p[HEAD], p[HEAD + 1]
    c1, s1, c2, s2 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    e2 = u1 / (c1 * c2)
    e1 = c1**2 * c2**3 * u2 / (a2 * a3) - 3 * a2 * c1 * s1**2 * s2 * e2 / c2
    return e1, e2


@jitable
def qdot(p: np.ndarray, q: np.ndarray, z1: float, z2: float, qd: np.ndarray) -> None:
    """q̇ of the part along ζ = (z1, z2) into ``qd`` (3 or 4,)."""
    if p[0] == PLATFORM_CHART:
        qd[0], qd[1], qd[2] = z1 * math.cos(q[2]), z1 * math.sin(q[2]), z2
        return
    a2, a3 = p[HEAD], p[HEAD + 1]
    c1, s1, c2, s2 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    qd[0], qd[1], qd[2], qd[3] = z1, a2 * s1 * z2, a3 * s2 * c1 * z2, c1 * c2 * z2


@jitable
def zeta_from_inputs_dot(
    p: np.ndarray, q: np.ndarray, x: np.ndarray, qd: np.ndarray, w: tuple, wd: tuple
) -> tuple:
    """D ζ/dt of the inputs w changing at ``wd`` along q̇ = ``qd``."""
    u1, u2 = w
    u1d, u2d = wd
    if p[0] == PLATFORM_CHART:
        return -u2d - u1d * x[2] - u1 * (x[1] * qd[2]), u1d
    a2, a3 = p[HEAD], p[HEAD + 1]
    c1, s1, c2, s2 = math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1])
    t1d, t2d = qd[0], qd[1]
    e2 = u1 / (c1 * c2)
    e2d = u1d / (c1 * c2) + e2 * (s1 / c1 * t1d + s2 / c2 * t2d)
    A = c1**2 * c2**3 / (a2 * a3)
    Ad = (-2 * c1 * s1 * c2**3 * t1d - 3 * c1**2 * c2**2 * s2 * t2d) / (a2 * a3)
    B = 3 * a2 * c1 * s1**2 * s2 / c2
    Bd = 3 * a2 * ((2 * s1 * c1**2 - s1**3) * s2 / c2 * t1d + c1 * s1**2 / c2**2 * t2d)
    return Ad * u2 + A * u2d - Bd * e2 - B * e2d, e2d


@jitable
def chained_rhs(x: np.ndarray, u1: float, u2: float, xd: np.ndarray) -> None:
    """ẋ of the chained system at x under (u1, u2) into ``xd`` (n,)."""
    xd[0], xd[1] = u1, u2
    for i in range(2, x.shape[0]):
        xd[i] = x[i - 1] * u1
