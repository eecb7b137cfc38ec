r"""Zhang & Hirschorn's discontinuous stabilizer for the (2,0) platform (paper §5.2).

In the target's frame, with :math:`\theta_d = 2\arctan(y/x)` the tangent at
(x, y) of the circle through (x, y) and the origin centred on the y axis,
and :math:`e = \theta - \theta_d` wrapped to (−π, π]:

.. math::
    \omega_r = \begin{cases} -k_1\,\mathrm{sign}(e) & |e| > \epsilon\\
                             -\frac{k_1}{\epsilon} e & |e| \le \epsilon\end{cases},\qquad
    v_r = \begin{cases} 0 & |e| > \epsilon\\
                        -k_2 (x^2 + y^2) & x \ge 0,\ |e| \le \epsilon\\
                        +k_2 (x^2 + y^2) & x < 0,\ |e| \le \epsilon\end{cases}

On x = 0, y ≠ 0 we use θd = π (the limit of 2 arctan(y/x) mod 2π); at the
origin θd = 0. e is wrapped so that θ is treated as an orientation (the
paper leaves this implicit; it does not change the 7.2 run, where
|e| < π throughout).

Gain condition: 2 k2 (1 + ε) M ≤ k1 with M = max(|x0|, |y0|) (the paper's
region G) guarantees that once the band |e| ≤ ε is entered it is never
left. It is sufficient, not necessary; we refuse gains that violate it
unless ``allow_gain_violation`` is set, in which case we warn.

Step size. Inside the band the heading error obeys ė = −(k1/ε) e + ..., a
mode of rate k1/ε (1e5 1/s for the paper's gains); outside it θ moves at
k1 rad/s. A fixed step h resolves both when h·k1/ε ≤ 1: each step moves
θ by at most ε (half the band's width, so the band cannot be jumped), and
h times the in-band rate is at most 1 (RK4 is stable and non-oscillating
there). :meth:`ZhangHirschorn.max_step` returns that bound and the runner
refuses larger steps.

**On a sampled dynamic plant** (mujoco, a 2 kHz loop) the band's rate K = k1/ε cannot be
closed: a loop sampled every h follows a gain of at most about 1/h, and the exact
linearization follows ζr with the lag 1/Km. There the in-band heading law is, with a
bounded gain k_h < K (``band_gain``; :func:`sampled_band_gain` gives
min(K, 1/(4h), Km/4)),

.. math:: \omega_r = -k_h e + \Big(1 - \frac{k_h}{K}\Big)\dot\theta_d,\qquad
          \dot\theta_d = v_r\,\frac{2 (x \sin\theta - y \cos\theta)}{x^2 + y^2},

θ̇d the tangent's rate along the commanded motion. This is the paper's law at
k_h = K, and for any k_h its heading error obeys ė = −k_h e − (k_h/K) θ̇d: the same
steady lag e = −θ̇d/K as the paper's law, reached at the rate k_h the loop can follow.
Departures from the paper, both only where ``band_gain`` < K: this gain and its
feed-forward term.

**Its jump.** ζr jumps where the band is entered: v_r from 0 to ∓k2 r². Outside the
band v = 0, so θd is still and e moves at k1; the jump is (|e| − ε)/k1 of the law's
clock away (:meth:`ZhangHirschorn.time_to_jump`, which the governor brakes for).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from math import atan, cos, pi, sin
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, StrictBool

from nhmm.compiled import jitable
from nhmm.config_types import GAIN, LawConfig, Rng, StrictNum
from nhmm.control import law_numbers
from nhmm.control.base import PartController
from nhmm.control.kernel_part import KernelPart
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError, NhmmWarning
from nhmm.geometry import PoseFrame, wrap_angle
from nhmm.kinematics.chart import Vec
from nhmm.kinematics.chart_kernels import platform_from_chained, platform_relative
from nhmm.kinematics.unicycle import PlatformChart

jitable(wrap_angle)  # compiled into the step too (geometry itself imports nothing of nhmm)


@jitable
def tangent_angle(x: float, y: float) -> float:
    """θd(x, y) = 2 arctan(y / x); π on x = 0, y ≠ 0; 0 at the origin."""
    if x != 0.0:
        return 2.0 * atan(y / x)
    return 0.0 if y == 0.0 else pi


@jitable
def _tangent_rate_per_v(x: float, y: float, th: float) -> float:
    """The tangent's rate per unit speed, g = 2 (x sin θ − y cos θ) / r² (θ̇d = v g)."""
    r2 = x * x + y * y
    return 2.0 * (x * sin(th) - y * cos(th)) / r2 if r2 > 0 else 0.0


@jitable
def _tangent_rate_per_v_grad(x: float, y: float, th: float) -> tuple:
    """∂g/∂(x, y, θ) of :func:`_tangent_rate_per_v`."""
    r2 = x * x + y * y
    if r2 == 0:
        return 0.0, 0.0, 0.0
    s, c = sin(th), cos(th)
    a = 2.0 * (x * s - y * c)
    return (
        2.0 * s / r2 - 2.0 * a * x / (r2 * r2),
        -2.0 * c / r2 - 2.0 * a * y / (r2 * r2),
        2.0 * (x * c + y * s) / r2,
    )


@jitable
def zh_reference(
    p: np.ndarray,
    t: float,
    q: np.ndarray,
    zeta: np.ndarray,
    has_zeta: bool,
    zr: np.ndarray,
    zrd: np.ndarray,
) -> int:
    """(ζr, ζ̇r) of the stabilizer at the pose q into ``zr``, ``zrd`` (module doc), in the
    target's frame (the platform chart's head of ``p``); ``p[p[2]:]`` = (k1, k2, ε, k_h,
    1 − k_h/K). ζ̇r along ``zeta`` if ``has_zeta``, else along ζr; 0 outside the band
    (ζr is piecewise constant there). Returns 0.
    """
    o = int(p[2])
    x, y, th = platform_relative(p, q)
    k1, k2, eps, kh, ff = p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4]
    e = wrap_angle(th - tangent_angle(x, y))
    if abs(e) > eps:
        zr[0], zr[1] = 0.0, -k1 if e > 0 else k1
        zrd[0], zrd[1] = 0.0, 0.0
        return 0
    r2 = x * x + y * y
    v0 = -k2 * r2 if x >= 0 else k2 * r2
    w0 = -k1 / eps * e if ff == 0.0 else -kh * e + ff * v0 * _tangent_rate_per_v(x, y, th)
    zr[0], zr[1] = v0, w0
    v, w = (zeta[0], zeta[1]) if has_zeta else (v0, w0)
    xd, yd = v * cos(th), v * sin(th)
    thd_dot = 2.0 * (x * yd - y * xd) / r2 if r2 > 0 else 0.0
    r2dot = 2.0 * (x * xd + y * yd)
    vdot = -k2 * r2dot if x >= 0 else k2 * r2dot
    if ff == 0.0:
        zrd[0], zrd[1] = vdot, -k1 / eps * (w - thd_dot)
        return 0
    g = _tangent_rate_per_v(x, y, th)
    gx, gy, gth = _tangent_rate_per_v_grad(x, y, th)
    g_dot = gx * xd + gy * yd + gth * w
    zrd[0], zrd[1] = vdot, -kh * (w - thd_dot) + ff * (vdot * g + v0 * g_dot)
    return 0


@jitable
def zh_sigma(p: np.ndarray, x: float, y: float, th: float) -> float:
    """Clock time [s] until ζr jumps at the band edge, at the pose (x, y, θ) in the target's
    frame: (|e| − ε) / k1 outside the band, inf inside (module doc).
    """
    o = int(p[2])
    k1, eps = p[o], p[o + 2]
    e = wrap_angle(th - tangent_angle(x, y))
    return max(abs(e) - eps, 0.0) / k1 if abs(e) > eps else math.inf


@jitable
def zh_time_to_jump(p: np.ndarray, t: float, q: np.ndarray) -> float:
    """:func:`zh_sigma` at the platform pose q (3,) (the law is in q, as :func:`zh_reference`)."""
    x, y, th = platform_relative(p, q)
    return zh_sigma(p, x, y, th)


@jitable
def zh_chained_time_to_jump(p: np.ndarray, t: float, x: np.ndarray) -> float:
    """:func:`zh_sigma` at the chained state x (3,) of the pose in the target's frame
    (:func:`~nhmm.kinematics.chart_kernels.platform_from_chained`: a few ulp of the
    distance off :func:`zh_time_to_jump` at the pose itself), for a caller that has x only.
    """
    xr, yr, th = platform_from_chained(x)
    return zh_sigma(p, xr, yr, th)


@dataclass(frozen=True)
class ZhangHirschorn(KernelPart):
    """Zhang–Hirschorn stabilizer of the platform at a target pose; its step is
    :func:`zh_reference` (:mod:`nhmm.control.law_kernels`).

    Args:
        k1: Rotation gain [rad/s], > 0.
        k2: Translation gain [1/(m s)], > 0.
        epsilon: Half-width of the heading band [rad], > 0.
        start: Initial pose (x, y, θ) [m, m, rad], for the gain condition.
        target: Target pose (x, y, θ) [m, m, rad]; the law runs in its frame.
        allow_gain_violation: Warn instead of refusing when 2 k2 (1+ε) M > k1.
        band_gain: k_h of the in-band heading loop [1/s]; None: the paper's k1/ε (module
            doc: a sampled plant needs less).
    """

    time_invariant: ClassVar[bool] = True
    """ζr depends on q only (∂ζr/∂t = 0; the governor skips computing it)."""
    kernel_kind: ClassVar[int] = law_numbers.ZHANG_HIRSCHORN
    """The law's number (:mod:`nhmm.control.law_numbers`)."""
    kernel_time_to_jump: ClassVar[bool] = True
    """Its :meth:`time_to_jump` is :func:`zh_time_to_jump`, in the law table."""

    k1: float
    k2: float
    epsilon: float
    start: tuple[float, float, float]
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    _frame: PoseFrame = field(init=False, repr=False, compare=False)
    allow_gain_violation: bool = False
    band_gain: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "_frame", PoseFrame(tuple(self.target)))  # type: ignore[arg-type]
        for name in ("k1", "k2", "epsilon"):
            if not (getattr(self, name) > 0):
                raise ControllerSetupError(
                    f"Zhang-Hirschorn {name} = {getattr(self, name)!r}: must be > 0"
                )
        xr, yr, _ = self.relative_pose(self.start)
        region = max(abs(xr), abs(yr))
        lhs = 2 * self.k2 * (1 + self.epsilon) * region
        if lhs > self.k1:
            msg = (
                f"Zhang-Hirschorn gain condition 2 k2 (1 + eps) M <= k1 fails: "
                f"2 * {self.k2} * (1 + {self.epsilon}) * {region:.6g} = {lhs:.6g} > k1 = {self.k1}"
                " (M = max(|x0|, |y0|) in the target frame); raise k1 or lower k2"
            )
            if not self.allow_gain_violation:
                raise ControllerSetupError(msg + ", or set allow_gain_violation = true")
            warnings.warn(msg, NhmmWarning, stacklevel=2)
        if self.band_gain is not None and not (0 < self.band_gain <= self.k1 / self.epsilon):
            raise ControllerSetupError(
                f"Zhang-Hirschorn band_gain = {self.band_gain!r}: allowed 0 < band_gain <= "
                f"k1 / epsilon = {self.k1 / self.epsilon:.6g}"
            )
        kh = math.nan if self.band_gain is None else self.band_gain
        numbers = [self.k1, self.k2, self.epsilon, kh, self.feedforward]
        self.set_params(PlatformChart(tuple(self.target)), numbers)  # type: ignore[arg-type]

    @property
    def feedforward(self) -> float:
        """1 − k_h / K: the weight of θ̇d in the in-band law (0 for the paper's law)."""
        if self.band_gain is None:
            return 0.0
        return 1.0 - self.band_gain * self.epsilon / self.k1

    def time_to_jump(self, t: float, q: Vec) -> float:
        """Clock time [s] until ζr jumps at the band edge: (|e| − ε) / k1 outside the band,
        inf inside (module doc): :func:`zh_time_to_jump`.
        """
        return float(zh_time_to_jump(self.p, float(t), np.asarray(q, dtype=float)))

    def max_step(self) -> float:
        """Largest fixed step [s] that resolves the band: ε / k1 (module doc)."""
        return self.epsilon / self.k1

    def relative_pose(self, q: Vec) -> tuple[float, float, float]:
        """Pose of ``q`` in the target's frame."""
        return self._frame.relative(q)


def sampled_band_gain(k1: float, epsilon: float, control_dt: float, Km: float) -> float | None:
    """k_h for a loop sampled every ``control_dt`` behind an exact linearization of gain Km:
    min(k1/ε, 1/(4 control_dt), Km/4) (module doc; Km = inf on the kinematic plant); None
    when that is the paper's k1/ε (so the law is the paper's once control_dt <= ε/(4 k1)).
    """
    K = k1 / epsilon
    kh = min(K, 0.25 / control_dt, 0.25 * Km)
    return None if kh >= K else kh


class ZhangHirschornConfig(LawConfig):
    """The ``zhang_hirschorn`` law's keys (scenario table ``[platform.controller]``)."""

    kind: Literal["zhang_hirschorn"]
    k1: GAIN
    k2: GAIN
    epsilon: Annotated[StrictNum, Rng(1e-9, 1.0)]
    allow_gain_violation: StrictBool = False
    band_gain: GAIN | None = Field(
        default=None,
        description="in-band heading gain k_h [1/s], at most k1/epsilon; default: the "
        "paper's k1/epsilon on the continuous plants, min(k1/epsilon, 1/(4 control_dt), "
        "Km/4) on mujoco (nhmm.control.zhang_hirschorn)",
    )


@law("zhang_hirschorn", part="platform", config=ZhangHirschornConfig)
def build_zhang_hirschorn(cfg: ZhangHirschornConfig, setup: PartSetup) -> PartController:
    """Zhang–Hirschorn's discontinuous stabilizer: turn to the tangent, then drive."""
    band_gain = cfg.band_gain
    if band_gain is None and setup.sampled:
        band_gain = sampled_band_gain(cfg.k1, cfg.epsilon, setup.control_dt, setup.Km)
    return ZhangHirschorn(
        cfg.k1,
        cfg.k2,
        cfg.epsilon,
        setup.start,  # type: ignore[arg-type]
        setup.target,  # type: ignore[arg-type]
        allow_gain_violation=cfg.allow_gain_violation,
        band_gain=band_gain,
    )
