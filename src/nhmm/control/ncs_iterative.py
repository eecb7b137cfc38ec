r"""Iterative NCS steering of the arm: open-loop plans, re-planned from the measured state.

Lucibello & Oriolo, *Stabilization via iterative state steering with
application to chained-form systems* (CDC 1996): apply an open-loop steering
plan of horizon T, measure the state at its end, steer again from there. The
plans here are :class:`~nhmm.control.ncs_polynomial.NCSPolynomial` plans of
the arm (θ1, θ2, θ3, φ) towards θ*, on the smooth clock by default, so ζr
is continuous at every re-plan.

φ (the output wheel after joint 2) is not part of the arm's target, but the
chained form can only be steered while x1 = φ − φ* moves: each new plan
therefore picks its own φ* = φ(t_k) + Δ. Which Δ: moving φ drags θ3 along
(θ̇3 / φ̇ = a3 tan θ2, and θ2* ≠ 0), so every correcting plan has to swing θ1
and θ2 out and back, and on a compliant robot the drift a plan adds grows
with that swing. The controller therefore tries Δ = ±10^(−3 … 0.5) (36
magnitudes, both signs), evaluates each plan's largest joint excursion
max_t max_i |θ_i(t) − θ_i*| on 41 instants, and takes the smallest — and
re-plans only while that is smaller than the excursion of the plan before
(a larger swing would add more drift than it removes).

Re-planning happens before every step, with the measured state: the check
(:func:`ncs_iterative_at_step`, in the law's kernel) asks for a plan at a plan's end,
and :meth:`IterativeNCS.plan` searches the candidates in Python; the laws themselves
stay pure functions of (t, q, ζ) between re-plans (the current plan's numbers in the
law's array p, evaluated by :func:`~nhmm.control.ncs_plan_kernel.ncs_plan`). Re-planning
stops after ``plans`` plans, when max_i |θ_i − θ_i*| ≤ ``tolerance``, or when no plan has
a smaller excursion than the last; then ζr = 0 (hold).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, StrictInt

from nhmm.compiled import jitable
from nhmm.config_types import LawConfig, Rng, StrictNum
from nhmm.control import law_numbers
from nhmm.control.base import PartController
from nhmm.control.kernel_part import KernelPart
from nhmm.control.ncs_plan_kernel import arm_q, open_loop_du, open_loop_u
from nhmm.control.ncs_polynomial import NCSPolynomial, Timing
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError, NhmmError
from nhmm.kinematics.chart import Vec
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios, max_joint_error

DELTAS = np.concatenate([s * np.logspace(-3.0, 0.5, 36) for s in (1.0, -1.0)])
"""Candidate moves Δ of φ for a correcting plan [rad]."""
SAMPLES = 41
"""Instants per plan at which its excursion is evaluated."""


SAME, PLAN = 0, 2
"""Outcomes of the check (:mod:`nhmm.control.law_kernels`)."""
T_PLAN, T0, HOLDING, DONE, PLANS, TOL, TH, PLAN_AT = 0, 1, 2, 3, 4, 5, 6, 9
"""In p from the law's offset o: the plans' horizon T [s], the current plan's start [s],
holding, plans made, the most plans, the tolerance [rad], θ* (3), and from PLAN_AT the
current plan's numbers (:meth:`NCSPolynomial.compiled`, at most :data:`PLAN_SIZE`)."""
PLAN_SIZE = 40
"""Room for a plan's numbers: 10 + 3 coefficients + 4 polynomials of at most 7 numbers."""


@jitable
def ncs_iterative_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """The current plan's inputs (:func:`~nhmm.control.ncs_plan_kernel.open_loop_u`); 0
    once the arm holds.
    """
    o = int(p[2])
    if p[o + HOLDING] != 0.0:
        return 0.0, 0.0
    return open_loop_u(p, o + PLAN_AT, t - p[o + T0], x)


@jitable
def ncs_iterative_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """The rates of :func:`ncs_iterative_u` along ẋ = ``xd``."""
    o = int(p[2])
    if p[o + HOLDING] != 0.0:
        return 0.0, 0.0
    return open_loop_du(p, o + PLAN_AT, t - p[o + T0], x, xd)


@jitable
def ncs_iterative_at_step(p: np.ndarray, t: float, x: np.ndarray) -> int:
    """At a plan's end: hold (within the tolerance, or after the last plan), else PLAN
    (:meth:`IterativeNCS.plan` searches, and holds if no candidate swings less).
    """
    o = int(p[2])
    if p[o + HOLDING] != 0.0 or t < p[o + T0] + p[o + T_PLAN] * (1.0 - 1e-9):
        return SAME
    q = arm_q(p, x)
    eps = max(abs(q[0] - p[o + TH]), abs(q[1] - p[o + TH + 1]), abs(q[2] - p[o + TH + 2]))
    if p[o + DONE] >= p[o + PLANS] or eps <= p[o + TOL]:
        p[o + HOLDING] = 1.0
        return SAME
    return PLAN


@dataclass
class IterativeNCS(KernelPart):
    """Iterative NCS steering of the arm towards θ* (see the module doc); its step is
    :func:`ncs_iterative_u`, :func:`ncs_iterative_du` and :func:`ncs_iterative_at_step`
    (:mod:`nhmm.control.law_kernels`).

    Args:
        ratios: Gear ratios a2, a3.
        target: θ* = (θ1*, θ2*, θ3*) [rad].
        q0: Arm configuration (θ1, θ2, θ3, φ) at t = 0.
        phi_target: φ* of the first plan [rad], ≠ φ(0).
        T: Horizon of each plan [s], > 0.
        plans: Largest number of plans, ≥ 1.
        tolerance: No new plan once max |θ − θ*| ≤ tolerance [rad], ≥ 0.
        timing: Clock of the plans (``"smooth"`` or ``"constant"``, see NCSPolynomial).
    """

    kernel_kind: ClassVar[int] = law_numbers.NCS_ITERATIVE
    """The law's number (:mod:`nhmm.control.law_numbers`)."""
    kernel_replans: ClassVar[bool] = True
    """Its check (:func:`ncs_iterative_at_step`) is in the kernel."""

    ratios: GearRatios
    target: tuple[float, float, float]
    q0: tuple[float, float, float, float]
    phi_target: float
    T: float
    plans: int = 4
    tolerance: float = 1e-6
    timing: str = "smooth"
    current: NCSPolynomial = field(init=False)
    """The current plan."""
    t_start: float = field(init=False, default=0.0)
    done: int = field(init=False, default=1)
    """Plans made so far."""
    excursion: float = field(init=False, default=0.0)
    """Largest joint excursion of the current plan [rad]."""
    history: list[tuple[float, float, float, float]] = field(init=False, default_factory=list)
    """(t_k, ε_k, Δ_k, excursion_k) of every plan after the first."""

    def __post_init__(self) -> None:
        if self.plans < 1:
            raise ControllerSetupError(f"iterative NCS plans = {self.plans}: must be >= 1")
        if not (self.tolerance >= 0):
            raise ControllerSetupError(
                f"iterative NCS tolerance = {self.tolerance!r}: must be >= 0"
            )
        self.current = self._plan(self.q0, self.phi_target)
        self.excursion = self._excursion(self.current)
        head = [self.T, 0.0, 0.0, 1.0, self.plans, self.tolerance, *self.target]
        self.set_params(self.current.chart, [*head, *[0.0] * PLAN_SIZE])
        self._write(self.current)

    def _write(self, plan: NCSPolynomial) -> None:
        """Put ``plan``'s numbers in p (its room: :data:`PLAN_SIZE`)."""
        compiled = plan.compiled()
        assert compiled is not None and compiled[1].size <= PLAN_SIZE  # an arm plan, n = 4
        at = int(self.p[2]) + PLAN_AT
        self.p[at : at + compiled[1].size] = compiled[1]

    def _plan(self, q: Vec, phi_target: float) -> NCSPolynomial:
        chart = ArmChart(self.ratios, (*self.target, phi_target))
        return NCSPolynomial(chart, tuple(float(v) for v in q), self.T, self.timing)

    def _excursion(self, plan: NCSPolynomial) -> float:
        return max(
            max_joint_error(plan.nominal_q(t), self.target)
            for t in np.linspace(0.0, self.T, SAMPLES).tolist()
        )

    def best_plan(self, q: Vec) -> tuple[float, float, NCSPolynomial] | None:
        """(excursion, Δ, plan) of the candidate plan from q with the smallest excursion."""
        best = None
        for delta in DELTAS.tolist():
            try:
                plan = self._plan(q, float(q[3]) + delta)
                exc = self._excursion(plan)
            except NhmmError:  # ill-conditioned, or it would leave the chart
                continue
            if best is None or exc < best[0]:
                best = (exc, delta, plan)
        return best

    def plan(self, t: float, q: np.ndarray) -> bool:
        """At a plan's end (t, measured q), with an error above the tolerance and plans
        left (:func:`ncs_iterative_at_step`): the candidate that swings least, if it swings
        less than the plan before (True); else hold (False: ζr stays 0).
        """
        o = int(self.p[2])
        best = self.best_plan(q)
        if best is None or best[0] >= self.excursion:
            self.p[o + HOLDING] = 1.0
            return False
        self.excursion, delta, self.current = best
        self._write(self.current)
        self.p[o + T0] = t
        self.done += 1
        self.p[o + DONE] = self.done
        self.history.append((t, max_joint_error(q, self.target), delta, self.excursion))
        return True

    def events(self) -> dict[str, list[float]]:
        """The start [s] of every plan after the first."""
        return {"plan_start_s": [h[0] for h in self.history]} if self.history else {}


class NCSIterativeConfig(LawConfig):
    """Iterative NCS steering of the arm (nhmm.control.ncs_iterative)."""

    kind: Literal["ncs_iterative"]
    T: Annotated[StrictNum, Rng(1e-3, 1e4)] = Field(description="horizon of each plan [s]")
    plans: Annotated[StrictInt, Field(ge=1, le=100)] = Field(
        default=4, description="largest number of plans"
    )
    tolerance: Annotated[StrictNum, Rng(0.0, 1.0)] = Field(
        default=1e-6, description="no new plan once max |θ − θ*| <= tolerance [rad]"
    )
    timing: Timing = Field(default="smooth", description="clock of the plans (see ncs_polynomial)")


@law("ncs_iterative", part="arm", config=NCSIterativeConfig)
def build_ncs_iterative(cfg: NCSIterativeConfig, setup: PartSetup) -> PartController:
    """NCS plans, each later one from the measured state with the φ move that swings least."""
    t = setup.target
    return IterativeNCS(
        setup.ratios,
        (t[0], t[1], t[2]),
        tuple(setup.start),  # type: ignore[arg-type]
        t[3],
        cfg.T,
        cfg.plans,
        cfg.tolerance,
        cfg.timing,
    )
