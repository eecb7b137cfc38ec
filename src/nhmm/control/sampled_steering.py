r"""Nonsmooth exponential stabilizer: sinusoidal steering re-planned every period to a
contracted state (homogeneous, ρ-exponential at a rate chosen by design).

Which law, and why. The issue asks for Pazderski, Kozłowski & Krysiak's polar-like
stabilizer (the paper's [6]), else Sørdalen & Egeland's (IEEE TAC 40(1), 1995). Neither
paper's equations are in the stored literature (only titles and abstracts), and neither
could be reconstructed with confidence, so neither name is put on a guess. This law has
the structure those two share — a feedback updated at discrete instants t_k = t0 + kT
from the measured state, smooth in between, discontinuous at the updates, exponential —
in the form of periodically updated open-loop control (Bennani & Rouchon 1995; P. Morin,
C. Samson, ESAIM COCV 4:1–35, 1999, whose abstract the search found: "periodically updated
open-loop controls that are continuous with respect to state initial conditions"). Every
detail below is derived here and tested in ``tests/test_sampled_steering.py``.

The law. At t_k take the measured x_k and plan, with :mod:`nhmm.control.sinusoidal`
(Murray–Sastry), the steering from x_k to the contracted state δ_c(x_k) in time T, where
δ_λ x = (λ^{r_i} x_i) is the dilation of :mod:`nhmm.control.homogeneous` (r = (1, 1, 2, …,
n−1)) and c ∈ (0, 1). To steer to a point x* ≠ 0 the plan works in the shifted
coordinates x' = :func:`nhmm.kinematics.chained.shift_to_target` (x, x*), which are
chained with the same inputs, with x' = 0 ⇔ x = x*. The u1 amplitude of the sinusoid
stages is a_k = α ρ(x_k).

Why it is exponential, exactly. Every piece of the plan is homogeneous: the shift
(x'_i = x_i − Σ_j x*_j x1'^{i−j}/(i−j)! has weight r_i), step 1 (u ∝ x'_1, x'_2) and the
stages (a_k ∝ ρ, b_k = Δx'_k / v_k[k] ∝ ρ^{k−1}/a_k^{k−2} ∝ ρ). So the plan from δ_λ x_k
is the plan from x_k with u scaled by λ, and on the kinematic system

.. math:: x(t_{k+1}) = \delta_c\,x(t_k),\qquad \rho(x(t_k)) = c^k \rho(x_0),\qquad
          \rho(x(t)) \le M\,c^{(t - t_0)/T - 1} \rho(x_0),

with M = sup over ρ(x_k) = 1 of max_t ρ along the plan (finite: the plan is continuous in
x_k on the unit sphere). The rate is λ = −ln(c)/T, set by the two keys. With a plant that
does not follow u exactly the update closes the loop: the period map is δ_c + O(ε)
(homogeneous of degree 1), so it still contracts while c + O(ε) < 1.

Nonsmoothness: u jumps at every t_k (and at the stage edges inside a period, as in
:mod:`nhmm.control.sinusoidal`); :meth:`SampledSteering.time_to_jump` reports the next.
"""

from __future__ import annotations

import math
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field

from nhmm.compiled import jitable
from nhmm.config_types import LawConfig, StrictNum
from nhmm.control import law_numbers
from nhmm.control.homogeneous import homogeneous_norm, weights
from nhmm.control.kernel_law import KernelLaw
from nhmm.control.registry import PartSetup, law
from nhmm.control.samson import Gain
from nhmm.control.sinusoidal import (
    PLANNED,
    SinusoidalConfig,
    SinusoidalSteering,
    plan_du,
    plan_time_to_jump,
    plan_u,
)
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chained import shift_to_target
from nhmm.kinematics.chart import Vec

UPDATE_TOL = 1e-9
"""An update is due when t is within this fraction of T of the next t_k (floating clocks)."""


class SampledSteeringConfig(LawConfig):
    """Keys of :class:`SampledSteering` (``kind = "sampled_steering"``).

    Attributes:
        period: T [s] between updates; allowed (0, 1e4]. u jumps at the updates and at the
            plan's stage edges T/(n−1) apart, so a fixed-step run should have its step
            divide T/(n−1) (the default 6 s gives 3 s and 2 s for n = 3, 4).
        contraction: c, the dilation factor aimed at per period; allowed 0 < c < 1. The
            rate is −ln(c)/T (default 0.125 per 6 s: 0.35/s).
        amplitude_gain: α in a_k = α ρ(x_k) [1/s]; allowed (0, 1e6].
    """

    kind: Literal["sampled_steering"] = "sampled_steering"
    period: Annotated[StrictNum, Field(gt=0.0, le=1e4)] = Field(
        default=6.0, description="T between updates [s]; stages of T/(n-1)"
    )
    contraction: Annotated[StrictNum, Field(gt=0.0, lt=1.0)] = Field(
        default=0.125, description="c, the dilation aimed at per period; rate -ln(c)/T"
    )
    amplitude_gain: Gain = Field(
        default=2.0, description="α in the u1 amplitude a_k = α ρ(x_k) [1/s]"
    )

    @property
    def rate(self) -> float:
        """λ = −ln(c)/T [1/s], the designed rate of ρ."""
        return -math.log(self.contraction) / self.period


STARTED, T_START, UPDATES, T_UPDATE, PLAN_AT = 1, 2, 3, 4, 5
"""Where, from the law's offset o (after T at o), p holds: 1 once started; the run's t0
[s]; the updates so far; the last update's time [s]; the current plan
(:class:`~nhmm.control.sinusoidal.SinusoidalSteering`'s numbers)."""


@jitable
def sampled_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """(u1, u2) of the current plan at time t [s] (x enters only at the updates)."""
    return plan_u(p, int(p[2]) + PLAN_AT, t)


@jitable
def sampled_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt between updates: the plan's ∂u/∂t."""
    return plan_du(p, int(p[2]) + PLAN_AT, t)


@jitable
def sampled_at_step(p: np.ndarray, t: float, x: np.ndarray) -> int:
    """PLAN (2) at the start and at the first step at or after the next t_k = t0 + kT
    (:meth:`SampledSteering.kernel_plan` re-plans from the measured x), else SAME (0).
    """
    o = int(p[2])
    period = p[o]
    if p[o + STARTED] == 0.0:
        return 2
    if t >= p[o + T_START] + p[o + UPDATES] * period - period * UPDATE_TOL:
        return 2
    return 0


@jitable
def sampled_time_to_jump(p: np.ndarray, t: float, x: np.ndarray) -> float:
    """Time [s] from t to the next jump of u: a stage edge of the current plan
    (:func:`~nhmm.control.sinusoidal.plan_time_to_jump`) or the next update t0 + kT,
    whichever is first (0 once an update is due).
    """
    o = int(p[2])
    to_update = p[o + T_START] + p[o + UPDATES] * p[o] - t
    inner = plan_time_to_jump(p, o + PLAN_AT, t)
    return max(min(inner, to_update), 0.0)


class SampledSteering(KernelLaw):
    """Sinusoidal steering to δ_c(x_k), re-planned at t_k = t0 + kT (module doc); its step
    is :func:`sampled_u`, :func:`sampled_du`, :func:`sampled_at_step`, its plans made in
    Python (:meth:`kernel_plan`) into ``p``; its jumps :func:`sampled_time_to_jump`.

    Args:
        n: Number of chained states, >= 3.
        config: Period, contraction, amplitude gain.
    """

    kernel_kind: ClassVar[int] = law_numbers.SAMPLED_STEERING
    kernel_replans: ClassVar[bool] = True

    def __init__(self, n: int, config: SampledSteeringConfig | None = None) -> None:
        if not (isinstance(n, int) and n >= 3):
            raise ControllerSetupError(f"sampled_steering: n = {n!r}: allowed an integer >= 3")
        self.n = n
        self.config = config or SampledSteeringConfig()
        self.r = weights(n)

    def _plan_law(self, amplitude: float) -> SinusoidalSteering:
        cfg = SinusoidalConfig(duration=self.config.period, amplitude=amplitude)
        return SinusoidalSteering(self.n, cfg)

    def kernel_numbers(self) -> list[float]:
        """(T, started = 0, t0, updates, t_update, the plan's numbers) (:data:`STARTED`)."""
        return [self.config.period, 0.0, 0.0, 0.0, 0.0, *self._plan_law(1.0).kernel_numbers()]

    def kernel_plan(self, p: np.ndarray, t: float, x: np.ndarray) -> None:
        """Start (the first call) and re-plan from the measured x at time t [s], into ``p``."""
        o = int(p[2])
        if p[o + STARTED] == 0.0:
            p[o + STARTED], p[o + T_START], p[o + UPDATES] = 1.0, float(t), 0.0
        c = self.config
        p[o + T_UPDATE] = float(t)
        p[o + UPDATES] += 1.0
        rho = homogeneous_norm(x, self.r, grad=False)[0]
        if rho == 0.0:
            p[o + PLAN_AT + PLANNED] = 0.0  # at the target: u = 0
            return
        target = x * c.contraction**self.r
        plan = self._plan_law(c.amplitude_gain * rho)
        plan.plan_into(p, o + PLAN_AT, float(t), shift_to_target(x, target))

    @property
    def _o(self) -> int:
        return int(self.p[2])

    @property
    def updates(self) -> int:
        """Plans made so far (the start's included)."""
        return int(self.p[self._o + UPDATES])

    def reset(self, t0: float, x0: Vec) -> None:
        """Plan the first period from the chained state ``x0`` at ``t0`` [s]."""
        self.p[self._o + STARTED] = 0.0
        self.kernel_plan(self.p, float(t0), np.asarray(x0, dtype=float))

    @property
    def next_update(self) -> float:
        """t_k = t0 + kT of the next update [s] (k = updates so far)."""
        return float(self.p[self._o + T_START] + self.updates * self.config.period)

    def ready(self) -> None:
        """Raise unless :meth:`reset` has started the law (it is evaluated directly)."""
        if self.p[self._o + STARTED] == 0.0:
            raise ControllerSetupError("sampled_steering: call reset(t0, x0) before u(t, x)")

    def at_step(self, t: float, x: Vec) -> bool:
        """Re-plan from the measured x at the first step at or after the next t_k = t0 + kT
        (the schedule stays anchored at t0: on a run whose step does not divide T an update
        is late by less than a step, and that plan lasts T from when it is made):
        :func:`sampled_at_step`, then :meth:`kernel_plan`.
        """
        self.ready()
        xa = np.asarray(x, dtype=float)
        if sampled_at_step(self.p, float(t), xa) == 0:
            return False
        self.kernel_plan(self.p, float(t), xa)
        return True


@law("sampled_steering", part="both", config=SampledSteeringConfig)
def build_sampled_steering(cfg: SampledSteeringConfig, setup: PartSetup) -> SampledSteering:
    """Sinusoidal steering re-planned every period to a contracted state (ρ-exponential)."""
    return SampledSteering(setup.chart.n, cfg)
