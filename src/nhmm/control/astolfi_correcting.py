r"""Hybrid arm feedback: Astolfi's law while |x1| is large, correcting plans from a switching set.

Phase 1 is Astolfi's discontinuous feedback in the arm's shifted chained
coordinates x (paper eqs. 13–16, :mod:`nhmm.control.astolfi`):

.. math:: u_1 = -k x_1,\qquad u_2 = \sum_{i=2}^{4} p_i\, x_i / x_1^{\,i-2},

with ξ_i = x_i / x1^(i−2) obeying ξ̇ = Λ ξ. On the kinematic arm ξ(t) = e^{Λt} ξ(0)
and x1(t) = x1(0) e^{−kt}, so x_i(t) = ξ_i(t) x1(t)^{i−2}: the state converges
like e^{−kt}(|ξ(0)| e^{λ_max t}) — exponentially, at the slower of k and the
slowest eigenvalue of Λ.

The switching set is S = {|x1| ≤ x1_switch}. On the mujoco arm the law's
sensitivity ∂ζr/∂θ grows like 1/x1² and meets the gear trains' compliance: its
onset (README, Dynamics) is at |x1| ≈ 0.57 for Km = 200 with joint feedback.
Outside S the gains are bounded (|u2| ≤ Σ |p_i| |x_i| / x1_switch^{i−2}), so
Astolfi's fast, smooth approach is kept where it is robust; on entry into S
(checked every :data:`CHECK_EVERY_S` of simulated time) the law hands over to the
correcting plans of :class:`nhmm.control.ncs_correcting.Corrector`. A
correction starts at rest and Astolfi's ζr there is not zero (u1 = −k x1_switch),
so a jump in ζr would hit the exact linearization (a torque kick Km·Δζr, which
saturates joint 1's motor on mujoco). The hand-over therefore first brakes
the law over :data:`BRAKE_S`: ζr = s(t) ζr_A(q) with s = 1 − σ((t − t_S)/T_b) on
the quintic clock σ. For a time-invariant law on a driftless system this is a
re-timing (q̇ = G(q) s ζr_A(q): the same path, traversed slower), so the arm
follows Astolfi's own path and comes to rest on it. Then come the correcting
plans of :class:`nhmm.control.ncs_correcting.Corrector`: short
plans in the unshifted chained coordinates z, each exact for the chained
system (Δ = e4/(z3 + e3/2), w = e3/Δ), re-planned from the measured state,
none within their dead-band (conditional integral, no pumping). On the kinematic
arm the first correction lands exactly (deadbeat): the hybrid reaches θ* at the end of its
first correction, which starts at t_S + T_b, t_S = ln(|x1(0)|/x1_switch)/k.

After Astolfi (Systems & Control Letters 1996) for phase 1 and Lucibello &
Oriolo's iterative steering (CDC 1996) for phase 2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nhmm.control.astolfi import Astolfi, AstolfiLaw
from nhmm.control.base import PartController
from nhmm.control.ncs_correcting import Corrector
from nhmm.control.ncs_polynomial import quintic
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import Vec
from nhmm.kinematics.ncs_arm import ArmChart

BRAKE_S = 0.25
"""How long [s] the hand-over slows Astolfi's law to rest (module doc)."""
CHECK_EVERY_S = 0.005
"""How often [s of simulated time] the hybrid looks for the switching set."""


@dataclass
class AstolfiCorrecting(PartController):
    """Astolfi's law outside |x1| ≤ x1_switch, then correcting plans (module doc).

    Args:
        phi_target: φ* of Astolfi's chart (x1 = φ − φ*) [rad].
        law: Astolfi's law in chained coordinates (n = 4).
        corrector: The corrections after the switch (its ratios and θ* are the law's too).
        x1_switch: The switching set's |x1| [rad], > the law's band.
    """

    phi_target: float
    law: AstolfiLaw
    corrector: Corrector
    x1_switch: float = 0.7
    switched_at: float | None = field(init=False, default=None)
    """Simulated time of the switch into the corrections (None: still Astolfi)."""
    _astolfi: Astolfi = field(init=False, repr=False)
    _next_check: float = field(init=False, default=0.0, repr=False)

    def __post_init__(self) -> None:
        if not (self.x1_switch > self.law.x1_deadband):
            raise ControllerSetupError(
                f"x1_switch = {self.x1_switch!r}: must exceed Astolfi's band "
                f"{self.law.x1_deadband:.3g} (in the band the law stands still)"
            )
        c = self.corrector
        self._astolfi = Astolfi(ArmChart(c.ratios, (*c.target, self.phi_target)), self.law)

    @property
    def corrections(self) -> int:
        """Corrections started so far."""
        return self.corrector.corrections

    def events(self) -> dict[str, list[float]]:
        """The switch into S (the brake's start) and each correction's start [s]."""
        if self.switched_at is None:
            return {}
        return {"switch_s": [self.switched_at], "correction_start_s": list(self.corrector.starts)}

    def at_step(self, t: float, q: Vec) -> bool:
        """Switch into the corrections on entry into S; then the corrector's. True when ζr's
        law changed.
        """
        if self.switched_at is not None:
            if t < self.switched_at + BRAKE_S * (1.0 - 1e-9):
                return False
            return self.corrector.at_step(t, q)
        if t < self._next_check:
            return False
        self._next_check = t + CHECK_EVERY_S
        if abs(self._astolfi.chart.to_chained(q)[0]) > self.x1_switch:
            return False
        self.switched_at = t
        return True

    def _brake(self, t: float) -> tuple[float, float] | None:
        """(s, ṡ) of the hand-over's brake at t, None outside it."""
        if self.switched_at is None:
            return 1.0, 0.0
        if self.corrector.started:
            return None
        tau = min(max((t - self.switched_at) / BRAKE_S, 0.0), 1.0)
        # σ as tau**3 (...) rather than quintic()'s (τ²)τ: the same polynomial, kept in the
        # association the hybrid's recorded numbers were made with (bit-identical runs)
        sigma, rate = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2), quintic(tau)[1]
        return 1.0 - sigma, -rate / BRAKE_S

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """ζr at (t, q): Astolfi's times the brake's factor (1 before the switch) until the
        corrector starts, then the corrector's.
        """
        brake = self._brake(t)
        if brake is None:
            return self.corrector.zeta_ref(t, q)
        a, b = self._astolfi.zeta_ref(t, q)
        return brake[0] * a, brake[0] * b

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) at (t, q), ζ̇r along ``zeta``: the brake's factor s and its rate ṡ
        applied to Astolfi's (product rule) until the corrector starts, then the corrector's.
        """
        brake = self._brake(t)
        if brake is None:
            return self.corrector.reference(t, q, zeta)
        s, sdot = brake
        (a, b), (ad, bd) = self._astolfi.reference(t, q, zeta)
        return (s * a, s * b), (s * ad + sdot * a, s * bd + sdot * b)
