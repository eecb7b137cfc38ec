r"""The governor: the command λ(t)·ζr(s, q) on the law's own clock s, with ṡ = λ.

**Re-timing.** Let ζr(s, q) be a kinematic law with its own clock s (a feedback law ignores s;
a plan is a function of it) on the driftless system q̇ = G(q) ζ. The governed command is

.. math:: \zeta_g(t, q) = \lambda(t)\, \zeta_r(s(t), q),\qquad \dot s = \lambda,\qquad
          0 < \lambda \le 1 .

On the kinematic plant (ζ = ζ_g) the closed loop is q̇ = λ G(q) ζr(s, q). With s as the
independent variable, dq/ds = q̇ / ṡ = G(q) ζr(s, q): the λ = 1 closed loop. So q(t) = q̂(s(t))
with q̂ the ungoverned solution: **the same path, traversed at ds/dt = λ**, for a
time-invariant feedback law and for a plan alike (the plan runs on s). Only the clock changes;
the run reaches q̂(s) at the time t(s) = ∫ ds / λ. Turn counts (reversals of x(t) = x̂(s(t)))
are unchanged too, since λ > 0.

**Its derivative** along the actual motion ζ, which the exact linearization needs:

.. math:: \dot\zeta_g = \dot\lambda\,\zeta_r + \lambda\,(\lambda\,\partial_s\zeta_r
          + \partial_q\zeta_r\,G\zeta),

with ∂_sζr = ``reference(s, q, 0)[1]`` and ∂_qζr Gζ = ``reference(s, q, ζ)[1]`` minus that
(every law's ζ̇r is affine in the ζ it is given: ∂_sζr + ∂_qζr G ζ).

**The choice of λ̇.** λ is continuous and piecewise linear: over the control step from t_k,
λ(t) = λ_k + λ̇_k (t − t_k), s(t) = s_k + λ_k (t − t_k) + ½ λ̇_k (t − t_k)². At t_k λ_k is
given, and the exact linearization's torque is *affine in λ̇*: τ(λ̇) = τ₀ + λ̇ τ₁ with τ₁ =
(B*)⁻¹ Q* ζr. The plant checks its limits along that line — |τ_i| ≤ margin · range, ‖f_t‖ ≤
margin · μ f_n at each wheel and gear contact, the forces by exact solves
(:mod:`nhmm.plants.mujoco.governor.traction`; they are not affine in τ) — and takes the
feasible λ̇ nearest its target (:mod:`nhmm.plants.mujoco.governor.governing`): growth at ρ
(``rate``) while holding λ keeps a cruise fraction of the margins, else holding, and braking
ahead of a known jump; within [(λ_min − λ_k)/dt, ρ]. When no λ̇ is feasible it takes the one
that violates the limits least. :func:`choose_rate` is the scalar search it uses (exact for a
convex excess).

**Known jumps.** A law whose ζr jumps at a place it can predict (Zhang–Hirschorn's band edge)
says how much clock time is left before it (``time_to_jump``, σ). λ is kept at or below
sqrt(2 β σ) + λ_min, the largest λ that a braking rate β brings to λ_min by the jump, so the
jump of ζ_g = λ ζr there is small. At the jump λ may drop once more, to the λ whose command λ
ζr⁺ is nearest the robot's motion ζ in the kinetic metric Q* (a jump of λ is still a re-timing:
s stays continuous). The cap is a target, not a bound: the plant brakes toward it only as hard
as its limits allow, and the re-projection takes up what is left at the jump. β is what the
plant can brake at, β̂: while the cap can bind (sqrt(2 ``brake`` σ) < 1), the plant tries λ̇ =
−β̂ against its limits each step and adapts β̂ (×1.05 when it fits, ×0.8 when not, within
[``brake``/100, ``brake``]); the cap uses β = β̂ / 2.

**One part on the clock.** A law that follows a reference in time (the circle tracking platform
of 7.1) must keep the run's time t. ``parts`` names the parts on the clock s; the others keep
their own command ζf(t, q) and its derivative ζ̇f. Since G is block-diagonal, each part's path
is then its own: the governed part's q̂(s(t)) and the other's ungoverned q(t). The command is
ζ_g = ζf + λ ζr (each on its own rows), still affine in λ̇ at t_k: τ₁ = (B*)⁻¹ Q* ζr with ζr
zero on the rows of the fixed part (:meth:`GovernedController.line`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from nhmm.control.base import RobotController, part_time_invariant, part_time_to_jump
from nhmm.control.retiming import (
    PARTS,
    SEARCH_ITERATIONS,
    Clock,
    GovernorLimits,
    adapted_brake,
    brake_binds,
    choose_rate,
    clock_mask,
    part_references,
    rate_limits,
    reprojected,
)
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import Vec
from nhmm.state import ARM_Q, NZETA, PLATFORM_Q

__all__ = [
    "PARTS",
    "SEARCH_ITERATIONS",
    "Clock",
    "GovernedController",
    "GovernorLimits",
    "choose_rate",
]


@dataclass(frozen=True)
class GovernedController(RobotController):
    """A :class:`RobotController` whose laws run on the clock s of :class:`Clock`; the plants
    call it like the controller it wraps. With ``limits`` None, λ stays at its start value
    (a fixed re-timing, any plant); else the plant chooses λ̇ each control step
    (:meth:`start_step`).

    Args:
        platform: The platform's law, as in :class:`RobotController`.
        arm: The arm's law, as in :class:`RobotController`.
        lam: λ at t = 0, in (0, 1].
        limits: How λ moves when the plant governs it; None: λ fixed.
        parts: The parts on the clock s (a subset of :data:`PARTS`, not empty); the others
            keep the run's time (module doc).
    """

    lam: float = 1.0
    limits: GovernorLimits | None = None
    parts: tuple[str, ...] = PARTS
    clock: Clock = field(default_factory=Clock, compare=False, repr=False)
    brake_estimate: list[float] = field(default_factory=lambda: [math.inf], compare=False)
    """β̂: the braking rate of λ the plant found feasible lately (module doc)."""
    _jump_memo: list[object] = field(
        default_factory=lambda: [None, math.inf], compare=False, repr=False
    )
    """The last :meth:`time_to_jump` call's key and result (asked several times a step)."""
    jump_due: list[bool] = field(default_factory=lambda: [False], compare=False)
    """A law's predicted jump falls within the current control step (module doc)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (0 < self.lam <= 1):
            raise ControllerSetupError(f"governor lambda = {self.lam!r}: allowed (0, 1]")
        if not self.parts or any(p not in PARTS for p in self.parts):
            raise ControllerSetupError(
                f"governor parts = {self.parts!r}: allowed a non-empty subset of {PARTS}"
            )
        self.clock.lam0 = self.lam

    @classmethod
    def around(
        cls,
        inner: RobotController,
        lam: float = 1.0,
        limits: GovernorLimits | None = None,
        parts: tuple[str, ...] = PARTS,
    ) -> GovernedController:
        """``inner``'s laws on the clock s: those of ``parts``; the others on the run's time."""
        return cls(inner.platform, inner.arm, lam=lam, limits=limits, parts=tuple(parts))

    @property
    def all_parts(self) -> bool:
        """Both parts run on the clock s."""
        return len(set(self.parts)) == len(PARTS)

    # ----- the laws on the clock s -----------------------------------------------------------
    def zeta_ref(self, t: float, q: Vec) -> list[float]:
        """ζ_g at t, shape (4,): λ ζr(s, q) on the clock's parts, ζf(t, q) on the others."""
        s, lam = self.clock.at(t)
        if self.all_parts:
            return [lam * v for v in super().zeta_ref(s, q)]
        m = clock_mask(self.parts)
        zr = part_references((self.platform, self.arm), self.parts, t, s, q, None)[0]
        return list((1.0 - m) * zr + lam * m * zr)

    def terms(self, t: float, q: Vec, zeta: Vec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ζr, ∂_sζr, ∂_sζr + ∂_qζr G ζ) at (s(t), q), each shape (4,) (module doc), of the
        parts on the clock (zero on the rows of the others: :meth:`fixed`).
        """
        s, _ = self.clock.at(t)
        if not self.all_parts:
            m = clock_mask(self.parts)
            zr, full = part_references((self.platform, self.arm), self.parts, t, s, q, zeta)
            if self._time_invariant:
                return m * zr, np.zeros(NZETA), m * full
            ds = part_references((self.platform, self.arm), self.parts, t, s, q, np.zeros(NZETA))[1]
            return m * zr, m * ds, m * full
        zr, full = super().reference(s, q, zeta)
        if self._time_invariant:
            return np.array(zr), np.zeros(NZETA), np.array(full)
        _, ds = super().reference(s, q, np.zeros(NZETA))
        return np.array(zr), np.array(ds), np.array(full)

    def fixed(self, t: float, q: Vec, zeta: Vec) -> tuple[np.ndarray, np.ndarray]:
        """(ζf, ζ̇f): the command and its derivative along ζ of the parts *not* on the clock,
        at the run's time t (zero on the rows of the parts on it), each shape (4,).
        """
        if self.all_parts:
            return np.zeros(NZETA), np.zeros(NZETA)
        m = 1.0 - clock_mask(self.parts)
        zr, full = part_references(
            (self.platform, self.arm), self.parts, t, self.clock.at(t)[0], q, zeta
        )
        return m * zr, m * full

    def line(self, t: float, q: Vec, zeta: Vec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ζr, ζ_g, ζ̇_g at λ̇ = 0): ζr of the parts on the clock (the direction λ̇ adds to
        ζ̇_g), the command ζf + λ ζr and its derivative ζ̇f + λ(λ ∂_sζr + ∂_qζr G ζ) along
        ζ; each shape (4,) (module doc).
        """
        zr, ds, full = self.terms(t, q, zeta)
        zf, zfd = self.fixed(t, q, zeta)
        lam = self.clock.at(t)[1]
        return zr, zf + lam * zr, zfd + lam * (lam * ds + (full - ds))

    @property
    def _time_invariant(self) -> bool:
        """The laws on the clock depend on q only (``time_invariant``): ∂_sζr = 0."""
        parts = (("platform", self.platform), ("arm", self.arm))
        return all(part_time_invariant(p) for name, p in parts if name in self.parts)

    def reference(self, t: float, q: Vec, zeta: Vec | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ζ_g, ζ̇_g) at t: λ ζr and λ̇ ζr + λ(λ ∂_sζr + ∂_qζr G ζ) (module doc)."""
        s, lam = self.clock.at(t)
        if zeta is None:  # ζ = ζ_g: the law's own ζ̇r along ζr is ∂_s + ∂_q G ζr
            if not self.all_parts:
                m = clock_mask(self.parts)
                zr, along = part_references((self.platform, self.arm), self.parts, t, s, q, None)
                g = (1.0 - m) + lam * m
                return g * zr, (1.0 - m) * along + m * (self.clock.lam_dot * zr + lam * lam * along)
            zr, along = super().reference(s, q, None)
            return lam * zr, self.clock.lam_dot * zr + lam * lam * along
        zr, cmd, cmd_dot = self.line(t, q, zeta)
        return cmd, cmd_dot + self.clock.lam_dot * zr

    def at_step(self, t: float, q: Vec) -> None:
        """Before each step: the parts' re-planning hooks, each on its own clock."""
        self._jump_memo[0] = None  # a law may change its mode here
        s = self.clock.at(t)[0]
        if self.all_parts:
            super().at_step(s, q)
            return
        changed = False
        for hook, sl in self._hooks:
            name = "platform" if sl == PLATFORM_Q else "arm"
            if hook(s if name in self.parts else t, q[sl]):
                changed = True
        if changed:
            self.forget()

    # ----- the plant's side ------------------------------------------------------------------
    def time_to_jump(self, t: float, q: Vec) -> float:
        """Clock time σ to the next jump of ζr a law on the clock predicts; inf when none
        does (a part off the clock is not braked for: λ does not scale its command).
        """
        key = (t, np.asarray(q, dtype=float).tobytes())
        if self._jump_memo[0] == key:
            return float(self._jump_memo[1])  # type: ignore[arg-type]
        s, _ = self.clock.at(t)
        out = math.inf
        for name, part, sl in (("platform", self.platform, PLATFORM_Q), ("arm", self.arm, ARM_Q)):
            if name in self.parts:
                out = min(out, part_time_to_jump(part, s, q[sl]))
        self._jump_memo[0], self._jump_memo[1] = key, out
        return out

    def rate_bounds(self, t: float, q: Vec, dt: float) -> tuple[float, float, float]:
        """[lo, hi] of λ̇ for the control step of ``dt`` from t (λ stays in [λ_min, 1] and
        grows at most at ρ), and the largest λ̇ that keeps λ at or below
        sqrt(2 β σ) + λ_min ahead of a known jump (inf when none is known). That last one
        is a target, not a bound: the plant brakes toward it as hard as its limits allow.
        """
        lim = self.limits
        assert lim is not None
        lam = self.clock.at(t)[1]
        sigma = self.time_to_jump(t, q)
        lo, hi, brake, due = rate_limits(
            lam, lim.lam_min, lim.rate, dt, sigma, self.brake_estimate[0], lim.brake
        )
        if due >= 0.0:
            self.jump_due[0] = due > 0.0
        return lo, hi, brake

    def reproject(self, t: float, zr: np.ndarray, zeta: np.ndarray, Q: np.ndarray) -> None:
        """After a jump of ζr: lower λ to the λ whose command is nearest the actual motion
        in the kinetic metric Q*, (ζr·Q*ζ)/(ζr·Q*ζr), if that is lower (module doc).
        """
        assert self.limits is not None
        self.jump_due[0] = False
        lam_p = reprojected(Q, zr, zeta, self.limits.lam_min)
        s, lam = self.clock.at(t)
        if lam_p < lam:  # False for NaN: ζr·Q*ζr <= 0
            self.clock.t0, self.clock.s0, self.clock.lam0, self.clock.lam_dot = t, s, lam_p, 0.0
            self.forget()

    def brake_matters(self, t: float, q: Vec) -> bool:
        """Whether a known jump is near enough for the braking cap to bind."""
        assert self.limits is not None
        return brake_binds(self.time_to_jump(t, q), self.limits.brake)

    def adapt_brake(self, fits: Callable[[float], bool]) -> None:
        """Try braking at λ̇ = −β̂ (``fits(λ̇)``: the plant's limits hold) and adapt β̂."""
        assert self.limits is not None
        b, top = self.brake_estimate[0], self.limits.brake
        self.brake_estimate[0] = adapted_brake(b, top, fits(-min(b, top)))

    def start_step(self, t: float, lam_dot: float) -> None:
        """Begin the control step at t with λ̇ = ``lam_dot`` (the plant's choice)."""
        self.clock.start_step(t, lam_dot)
        self.forget()

    def signals(self, t: float) -> dict[str, float]:
        """λ, λ̇ and s at t (for logs and recordings: :meth:`Clock.signals`)."""
        return self.clock.signals(t)
