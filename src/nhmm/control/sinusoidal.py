r"""Murray–Sastry sinusoidal steering of an n-state chained system, open loop.

Source: R. M. Murray, S. S. Sastry, "Nonholonomic motion planning: steering using
sinusoids", IEEE TAC 38(5):700–716, 1993 (the paper's [4]), Sec. IV (chained
systems): steer x1, x2 first, then each x_k (k = 3..n) in turn with

.. math:: u_1 = a \sin\omega\tau,\qquad u_2 = b_k \cos\big((k-2)\,\omega\tau\big),
          \qquad \tau \in [0, 2\pi/\omega),

which leaves x1..x_{k-1} where they were after the period and moves x_k by

.. math:: \Delta x_k = \frac{2\pi\, b_k}{\omega\,(k-2)!}\Big(\frac{a}{2\omega}\Big)^{k-2}.
   :label: dxk

The stored literature holds only the paper's abstract; the details below are derived here
(and tested in ``tests/test_sinusoidal.py``):

* **Exact flow.** For any inputs on [0, T], with X1(τ) = x1(τ) − x1(0),

  .. math:: x_i(T) = \sum_{j=2}^{i} x_j(0)\,\frac{X_1(T)^{i-j}}{(i-j)!}
            + \int_0^T u_2(\tau)\,\frac{(X_1(T) - X_1(\tau))^{i-2}}{(i-2)!}\,d\tau
            \quad (i \ge 2),

  (differentiate: ẋ_i = x_{i-1} u1). In a sinusoid stage X1(T) = 0, so the stage adds
  b_k v_k to x, v_k[i] = ∫ cos((k−2)ωτ) (−X1)^{i−2}/(i−2)! dτ with X1 = (a/ω)(1 − cos ωτ):
  independent of the state, zero for i < k (cos mθ is orthogonal to (1 − cos θ)^j, j < m),
  and :eq:`dxk` for i = k (the top Fourier coefficient of (1 − cos θ)^m is
  (−1)^m 2^{1−m}). Stage k also moves x_{k+1}..x_n; those are taken up by the later stages:
  b is the solution of a triangular linear system, so the plan reaches x = 0 exactly.
* **Step 1** (the paper leaves the input free): u = −(x1(0), x2(0)) (1 − cos ωτ)/T_s, which
  starts and ends at 0; its effect on x3..xn is the flow above.
* Quadrature. In a sinusoid stage the integrand is a trigonometric polynomial of degree
  ≤ 2(n−2) over one full period: the trapezoid rule on 8n equispaced nodes is exact for it
  (up to rounding; checked against :eq:`dxk`, to 1e-12 relative, for n ≤ 8). Step 1's
  integrand also holds powers of τ: Gauss–Legendre with 64 nodes, exact to rounding for
  the low-degree entire functions it meets (n ≤ 8: τ-degree ≤ 6 times one harmonic).

Timing: the n−1 stages have equal length T_s = duration/(n−1), ω = 2π/T_s. u2 jumps by
b_k at the start and end of each sinusoid stage (the source's inputs); :meth:`time_to_jump`
reports the next one. Before t0 and after the duration u = 0.
"""

from __future__ import annotations

import math
from typing import Annotated, ClassVar, Literal, TypeAlias

import numpy as np
from pydantic import Field

from nhmm.compiled import jitable
from nhmm.config_types import LawConfig, StrictNum
from nhmm.control import law_numbers
from nhmm.control.kernel_law import KernelLaw
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import Vec

GL_NODES, GL_WEIGHTS = np.polynomial.legendre.leggauss(64)


Positive: TypeAlias = Annotated[StrictNum, Field(gt=0.0, le=1e6)]
"""A finite number in (0, 1e6]."""


class SinusoidalConfig(LawConfig):
    """Keys of :class:`SinusoidalSteering` (``kind = "sinusoidal"``).

    Attributes:
        duration: Time T [s] from the start to the target; each of the n−1 stages takes
            T/(n−1), and u2 jumps at the stage edges, so a fixed-step run should have its
            step divide T/(n−1) (the default 12 s gives 6 s and 4 s for n = 3, 4). Allowed
            (0, 1e4].
        amplitude: a, the amplitude of u1 = a sin ωτ in the sinusoid stages [unit of x1 / s].
            Allowed (0, 1e6]. x1 swings by 2a/ω; a larger a needs a smaller b_k.
    """

    kind: Literal["sinusoidal"] = "sinusoidal"
    duration: Annotated[StrictNum, Field(gt=0.0, le=1e4)] = Field(
        default=12.0, description="time T from the start to the target [s]; n-1 stages of T/(n-1)"
    )
    amplitude: Positive = Field(
        default=1.0, description="a of u1 = a sin(ωτ) in the sinusoid stages [unit of x1 / s]"
    )


def chained_flow(x0: Vec, x1_rel: np.ndarray, u2: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """x(T) of the chained system from x0 by the exact flow (module doc).

    Args:
        x0: Start, shape (n,).
        x1_rel: X1(τ) = x1(τ) − x1(0) at the quadrature nodes, and X1(T) last; shape (m+1,).
        u2: u2 at the nodes, shape (m,).
        weights: Quadrature weights on [0, T], shape (m,).

    Returns:
        x(T), shape (n,).
    """
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    end = x1_rel[-1]
    out = np.empty(n)
    out[0] = x0[0] + end
    for i in range(1, n):  # 0-based: x[i] is the paper's x_{i+1}
        p = i - 1  # power of (X1(T) − X1(τ)) for the u2 integral
        acc = sum(x0[j] * end ** (i - j) / math.factorial(i - j) for j in range(1, i + 1))
        acc += float(np.sum(weights * u2 * (end - x1_rel[:-1]) ** p)) / math.factorial(p)
        out[i] = acc
    return out


PLANNED, T0, STAGES = 4, 5, 6
"""Where, from the law's offset o, p holds: 1 once planned; the plan's t0 [s]; then step 1's
(−x1(0), −x2(0)) and b_3..b_n (before them: duration, T_s, ω, a)."""


@jitable
def sinusoidal_stage(p: np.ndarray, o: int, t: float) -> tuple:
    """(stage, c1, c2, τ) at time t [s] of the plan at ``p[o:]``: stage 0 (step 1; c =
    −x1(0), −x2(0)) or k ≥ 3 (c = a, b_k), τ the time into it; stage −1 before the start,
    after the end, or unplanned.
    """
    dur, ts = p[o], p[o + 1]
    tau = t - p[o + T0]
    if p[o + PLANNED] == 0.0 or tau >= dur or tau < 0.0:
        return -1, 0.0, 0.0, 0.0  # before the start and after the end: u = 0
    idx = min(max(int(tau // ts), 0), int(p[1]) - 2)
    if idx == 0:
        return 0, p[o + STAGES], p[o + STAGES + 1], tau
    return idx + 2, p[o + 3], p[o + STAGES + 1 + idx], tau - idx * ts


@jitable
def plan_u(p: np.ndarray, o: int, t: float) -> tuple:
    """(u1, u2) at time t [s] of the plan at ``p[o:]``."""
    kind, c1, c2, tau = sinusoidal_stage(p, o, t)
    if kind < 0:
        return 0.0, 0.0
    ts, om = p[o + 1], p[o + 2]
    if kind == 0:
        s = (1 - math.cos(om * tau)) / ts
        return c1 * s, c2 * s
    return c1 * math.sin(om * tau), c2 * math.cos((kind - 2) * om * tau)


@jitable
def plan_du(p: np.ndarray, o: int, t: float) -> tuple:
    """d(u1, u2)/dt = ∂u/∂t at time t [s] of the plan at ``p[o:]``."""
    kind, c1, c2, tau = sinusoidal_stage(p, o, t)
    if kind < 0:
        return 0.0, 0.0
    ts, om = p[o + 1], p[o + 2]
    if kind == 0:
        s = om * math.sin(om * tau) / ts
        return c1 * s, c2 * s
    m = kind - 2
    return c1 * om * math.cos(om * tau), -c2 * m * om * math.sin(m * om * tau)


@jitable
def sinusoidal_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """(u1, u2) at time t [s]; open loop (x is not used)."""
    return plan_u(p, int(p[2]), t)


@jitable
def sinusoidal_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt along the motion: ∂u/∂t (the law is open loop)."""
    return plan_du(p, int(p[2]), t)


@jitable
def sinusoidal_at_step(p: np.ndarray, t: float, x: np.ndarray) -> int:
    """PLAN (2) until the plan from the start is made (:meth:`SinusoidalSteering.kernel_plan`),
    then SAME (0): the law is open loop.
    """
    return 2 if p[int(p[2]) + PLANNED] == 0.0 else 0


@jitable
def plan_time_to_jump(p: np.ndarray, o: int, t: float) -> float:
    """Time [s] from t to the next jump of u of the plan at ``p[o:]``: the start or end of
    a sinusoid stage k with b_k ≠ 0 (u2 = ±b_k there); inf when none is left or unplanned.
    """
    if p[o + PLANNED] == 0.0:
        return math.inf
    tau, ts = t - p[o + T0], p[o + 1]
    for k in range(3, int(p[1]) + 1):
        st0 = (k - 2) * ts
        if p[o + STAGES + k - 1] != 0.0:
            if st0 > tau:
                return st0 - tau
            if st0 + ts > tau:
                return st0 + ts - tau
    return math.inf


@jitable
def sinusoidal_time_to_jump(p: np.ndarray, t: float, x: np.ndarray) -> float:
    """Time [s] to the next jump of u (:func:`plan_time_to_jump`; x is not used)."""
    return plan_time_to_jump(p, int(p[2]), t)


class SinusoidalSteering(KernelLaw):
    """Murray–Sastry steering from the state at :meth:`reset` to x = 0 in ``duration``; its
    step is :func:`sinusoidal_u`, :func:`sinusoidal_du`, its plan made in Python at the
    first :func:`sinusoidal_at_step` (:meth:`kernel_plan`), into ``p``; its jumps
    :func:`sinusoidal_time_to_jump` (the table's ``law_time_to_jump``).

    Args:
        n: Number of chained states, >= 3.
        config: Duration and amplitude.
    """

    kernel_kind: ClassVar[int] = law_numbers.SINUSOIDAL
    kernel_replans: ClassVar[bool] = True

    def __init__(self, n: int, config: SinusoidalConfig | None = None) -> None:
        if not (isinstance(n, int) and n >= 3):
            raise ControllerSetupError(f"sinusoidal steering: n = {n!r}: allowed an integer >= 3")
        self.n = n
        self.config = config or SinusoidalConfig()
        self.stage_time = self.config.duration / (n - 1)
        self.omega = 2 * math.pi / self.stage_time

    def kernel_numbers(self) -> list[float]:
        """(duration, T_s, ω, a, planned = 0, t0, c1, c2, b_3..b_n) (:data:`PLANNED`)."""
        c = self.config
        return [c.duration, self.stage_time, self.omega, c.amplitude, 0.0, 0.0, *[0.0] * self.n]

    # -- planning ---------------------------------------------------------------------
    def _nodes(self) -> tuple[np.ndarray, np.ndarray]:
        ts = self.stage_time
        return 0.5 * ts * (GL_NODES + 1.0), 0.5 * ts * GL_WEIGHTS

    def stage_effect(self, k: int) -> np.ndarray:
        """v_k: what stage k does to x per unit b_k (module doc), shape (n,)."""
        m = 8 * self.n
        tau = self.stage_time * np.arange(m) / m
        w = np.full(m, self.stage_time / m)
        a, om = self.config.amplitude, self.omega
        x1_rel = np.append((a / om) * (1 - np.cos(om * tau)), 0.0)
        return chained_flow(np.zeros(self.n), x1_rel, np.cos((k - 2) * om * tau), w)

    def kernel_plan(self, p: np.ndarray, t: float, x: np.ndarray) -> None:
        """Plan from the chained state x (relative to the target) at time t [s] into ``p``."""
        self.plan_into(p, int(p[2]), t, x)

    def plan_into(self, p: np.ndarray, o: int, t: float, x: Vec) -> None:
        """Plan from x at time t [s] into ``p[o:]`` (:meth:`kernel_numbers`' layout)."""
        x0 = np.asarray(x, dtype=float)
        if x0.shape != (self.n,) or not np.all(np.isfinite(x0)):
            raise ControllerSetupError(
                f"sinusoidal steering: x0 = {x0.tolist()}: need {self.n} finite numbers"
            )
        ts, om = self.stage_time, self.omega
        tau, w = self._nodes()
        shape = (1 - np.cos(om * tau)) / ts
        x1_rel = np.append(-x0[0] * (tau / ts - np.sin(om * tau) / (2 * math.pi)), -x0[0])
        xs = chained_flow(x0, x1_rel, -x0[1] * shape, w)
        b = np.zeros(self.n - 2)
        effects = {k: self.stage_effect(k) for k in range(3, self.n + 1)}
        for k in range(3, self.n + 1):
            b[k - 3] = -xs[k - 1] / effects[k][k - 1]
            xs = xs + b[k - 3] * effects[k]
        p[o : o + 4] = self.kernel_numbers()[:4]
        p[o + T0], p[o + STAGES], p[o + STAGES + 1] = float(t), -x0[0], -x0[1]
        p[o + STAGES + 2 : o + STAGES + self.n] = b
        p[o + PLANNED] = 1.0

    def reset(self, t0: float, x0: Vec) -> None:
        """Plan from the chained state ``x0`` (relative to the target) at time ``t0`` [s]."""
        self.kernel_plan(self.p, t0, np.asarray(x0, dtype=float))

    @property
    def planned(self) -> bool:
        """Whether :meth:`reset` has made a plan."""
        return bool(self.p[int(self.p[2]) + PLANNED])

    @property
    def amplitudes(self) -> list[float]:
        """b_3..b_n of the plan."""
        o = int(self.p[2]) + STAGES + 2
        return self.p[o : o + self.n - 2].tolist()

    def ready(self) -> None:
        """Raise unless :meth:`reset` has made a plan (the law is evaluated directly)."""
        if not self.planned:
            raise ControllerSetupError("sinusoidal steering: call reset(t0, x0) before u(t, x)")


@law("sinusoidal", part="both", config=SinusoidalConfig)
def build_sinusoidal(cfg: SinusoidalConfig, setup: PartSetup) -> SinusoidalSteering:
    """Murray–Sastry sinusoidal steering, open loop, start to target in `duration`."""
    return SinusoidalSteering(setup.chart.n, cfg)
