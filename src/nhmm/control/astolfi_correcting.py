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

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from nhmm.compiled import jitable
from nhmm.control import law_numbers
from nhmm.control.astolfi import AstolfiLaw, astolfi_du, astolfi_u
from nhmm.control.kernel_part import KernelPart
from nhmm.control.ncs_correcting import (
    CHANGED,
    SAME,
    SIZE,
    STARTED,
    Corrector,
    corrector_at_step,
    corrector_inputs,
)
from nhmm.control.ncs_polynomial import quintic
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.ncs_arm import ArmChart

BRAKE_S = 0.25
"""How long [s] the hand-over slows Astolfi's law to rest (module doc)."""
CHECK_EVERY_S = 0.005
"""How often [s of simulated time] the hybrid looks for the switching set."""
SWITCH, SWITCHED_AT, NEXT_CHECK, CORR = 5, 6, 7, 8
"""In p from the law's offset o: Astolfi's numbers (k, δ, p2..p4: :func:`astolfi_u`'s),
then x1_switch, the switch's time (NaN before it), the next check's time [s], and from
o + CORR the corrector (:class:`~nhmm.control.ncs_correcting.Corrector`)."""


@jitable
def _brake(p: np.ndarray, o: int, t: float) -> tuple:
    """(s, ṡ) of the hand-over's brake at t: (1, 0) before the switch."""
    t_s = p[o + SWITCHED_AT]
    if math.isnan(t_s):
        return 1.0, 0.0
    tau = min(max((t - t_s) / BRAKE_S, 0.0), 1.0)
    # σ as tau**3 (...) rather than quintic()'s (τ²)τ: the same polynomial, kept in the
    # association the hybrid's recorded numbers were made with
    sigma, rate = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2), quintic(tau)[1]
    return 1.0 - sigma, -rate / BRAKE_S


@jitable
def _inputs(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray, rate: bool) -> tuple:
    """(u1, u2), or with ``rate`` their rates along ẋ = ``xd``: Astolfi's times the brake's
    factor s until the corrector starts (ζr is linear in the inputs; the rates by the
    product rule), then the corrector's.
    """
    o = int(p[2])
    c = o + CORR
    if p[c + STARTED] != 0.0:
        u1, u2, u1d, u2d = corrector_inputs(p, c, t)
        return (u1d, u2d) if rate else (u1, u2)
    s, sd = _brake(p, o, t)
    a1, a2 = astolfi_u(p, t, x)
    if not rate:
        return s * a1, s * a2
    d1, d2 = astolfi_du(p, t, x, xd)
    return s * d1 + sd * a1, s * d2 + sd * a2


@jitable
def astolfi_correcting_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """The hybrid's inputs (u1, u2) at the chained state x (:func:`_inputs`)."""
    return _inputs(p, t, x, x, False)


@jitable
def astolfi_correcting_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """The rates of :func:`astolfi_correcting_u` along ẋ = ``xd``."""
    return _inputs(p, t, x, xd, True)


@jitable
def astolfi_correcting_at_step(p: np.ndarray, t: float, x: np.ndarray) -> int:
    """Switch into the corrections on entry into S (checked every CHECK_EVERY_S); after the
    brake, the corrector's check.
    """
    o = int(p[2])
    t_s = p[o + SWITCHED_AT]
    if not math.isnan(t_s):
        if t < t_s + BRAKE_S * (1.0 - 1e-9):
            return SAME
        return corrector_at_step(p, o + CORR, t, x)
    if t < p[o + NEXT_CHECK]:
        return SAME
    p[o + NEXT_CHECK] = t + CHECK_EVERY_S
    if abs(x[0]) > p[o + SWITCH]:
        return SAME
    p[o + SWITCHED_AT] = t
    return CHANGED


@dataclass
class AstolfiCorrecting(KernelPart):
    """Astolfi's law outside |x1| ≤ x1_switch, then correcting plans (module doc); its step
    is :func:`astolfi_correcting_u`, :func:`astolfi_correcting_du` and
    :func:`astolfi_correcting_at_step` (:mod:`nhmm.control.law_kernels`).

    Args:
        phi_target: φ* of Astolfi's chart (x1 = φ − φ*) [rad].
        law: Astolfi's law in chained coordinates (n = 4).
        corrector: The corrections after the switch (its ratios and θ* are the law's too).
        x1_switch: The switching set's |x1| [rad], > the law's band.
    """

    kernel_kind: ClassVar[int] = law_numbers.ASTOLFI_CORRECTING
    """The law's number (:mod:`nhmm.control.law_numbers`)."""
    kernel_replans: ClassVar[bool] = True
    """Its check (:func:`astolfi_correcting_at_step`) is in the kernel."""

    phi_target: float
    law: AstolfiLaw
    corrector: Corrector
    x1_switch: float = 0.7

    def __post_init__(self) -> None:
        if not (self.x1_switch > self.law.x1_deadband):
            raise ControllerSetupError(
                f"x1_switch = {self.x1_switch!r}: must exceed Astolfi's band "
                f"{self.law.x1_deadband:.3g} (in the band the law stands still)"
            )
        if self.law.n != 4:
            raise ControllerSetupError(f"the arm's Astolfi law needs n = 4, got {self.law.n}")
        c = self.corrector
        chart = ArmChart(c.ratios, (*c.target, self.phi_target))
        nums = [self.law.k, self.law.x1_deadband, *self.law.p, self.x1_switch, math.nan, 0.0]
        self.set_params(chart, [*nums, *c.numbers()])
        assert len(nums) == CORR and len(self.p) == int(self.p[2]) + CORR + SIZE

    @property
    def switched_at(self) -> float | None:
        """Simulated time of the switch into the corrections (None: still Astolfi)."""
        t_s = float(self.p[int(self.p[2]) + SWITCHED_AT])
        return None if math.isnan(t_s) else t_s

    @property
    def corrections(self) -> int:
        """Corrections started so far."""
        return self.corrector.corrections

    def events(self) -> dict[str, list[float]]:
        """The switch into S (the brake's start) and each correction's start [s]."""
        if self.switched_at is None:
            return {}
        return {"switch_s": [self.switched_at], "correction_start_s": list(self.corrector.starts)}

    def plan(self, t: float, q: np.ndarray) -> None:
        """The correction due at (t, q) (:meth:`Corrector.plan`)."""
        self.corrector.plan(self.p, int(self.p[2]) + CORR, t, q)
