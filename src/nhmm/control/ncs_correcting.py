r"""NCS steering with correcting plans about the target: feedback that reaches θ* and holds it.

The first plan is the NCS polynomial plan to θ* (smooth clock). After it, the
arm is corrected from the measured state, again and again, by short plans in
the arm's *unshifted* chained coordinates z (paper eq. 9), in which

.. math:: \dot z_1 = u_1,\quad \dot z_2 = u_2,\quad \dot z_3 = z_2 u_1,\quad \dot z_4 = z_3 u_1,

z1 = φ is free (not part of the target) and z2, z3, z4 encode θ1, θ2, θ3. A polynomial
plan for a small correction would swing the joints 0.24 rad from 1.4e-3 (its path is
fixed by geometry, det M ∝ b0³). At the target, though, z3* = a3 tan θ2* ≠ 0 and z2* ≠ 0, so a
φ move at fixed z2 shifts z3 and z4 at first order. A correction is a sequence
of segments, each moving one input on a quintic clock (so ζr starts and ends
at 0):

1. (optional) u1 only, φ += d0 at z2 = z2(0): z3 += z2 d0, z4 += z3 d0 + z2 d0²/2;
2. u2 only: z2 → w;
3. u1 only, φ += Δ at z2 = w: z3 += w Δ, z4 += z3 Δ + w Δ²/2;
4. u2 only: z2 → z2*.

With e3, e4 the errors after step 1, steps 3 and 4 land exactly on
(z2*, z3*, z4*) for

.. math:: \Delta = \frac{e_4}{z_3 + e_3/2},\qquad w = \frac{e_3}{\Delta},

well conditioned because z3 ≈ z3* ≠ 0. d0 is chosen on a grid in [−d_max, d_max]
to keep |w − z2*| (the θ1 swing) small; the swing cannot go below
≈ sqrt(z3* e3), the price of moving z3 through the bracket of the two inputs.

Holding. Each correction swings the joints by about sqrt(z3* e) (1.3e-3 rad from 1e-5):
corrections are made only while they help:

* dead-band: a correction that ends with max |θ − θ*| ≤ ``tolerance`` is the last one;
  the arm is then held (ζr = 0) until its error exceeds :data:`RESUME` × tolerance;
* floor: :data:`STRIKES` corrections in a row each ending above :data:`IMPROVE` × its
  start end them too (the landings' precision is reached); the band widens to that error;
* conditional integral on the aim of z3, z4 (θ2, θ3): the k-th correction aims at
  z* + b_k, b_{k+1} = b_k + k_i (z* − z_k) only when z* − z_k has the sign of the last
  landing error (a bias such as creep); a sign change (a swing, b overshooting) leaves b
  alone, and in the band b is frozen: it neither pumps nor winds up.

Duration: on mujoco a 0.5 s correction ends with the arm still moving (error at the tick
1.6e-4…1.8e-4, at rest 5.7e-6…7.6e-6) and the floor judged transients; a 2 s one (the
bundled scenarios) ends at rest: over 20–60 s 1.7e-6 (``feedback_7_1_arm``), 5.7e-7
(``hybrid_7_1_arm``), open loop 1.32e-3; ≤ 1.2e-5, ≤ 1/25 of it on 24 random targets.

After Lucibello & Oriolo's iterative steering (CDC 1996) with piecewise-constant-direction
steering of chained systems (Murray & Sastry, IEEE TAC 1993, §3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from nhmm.control.base import PartController, inputs_reference
from nhmm.control.correction_plan import Correction, correction
from nhmm.control.ncs_polynomial import NCSPolynomial
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import Vec
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios, chained_from_joint, max_joint_error

RESUME = 2.0
"""Hysteresis: a held arm is corrected again beyond RESUME × its band (module doc)."""
IMPROVE = 0.5
"""A correction ending above IMPROVE × its starting error did not help (module doc)."""
STRIKES = 1
"""Corrections in a row that do not help before the corrector holds (module doc)."""


@dataclass
class Corrector:
    """Correcting plans from the measured state toward θ*, with integral action (module doc).

    The phase after a first law (an NCS plan, or Astolfi's feedback): call :meth:`at_step`
    with the measured arm configuration once the first law is done; it plans the next
    correction whenever the last has ended. Corrections end on a clock of period T_correct
    from t = 0 (a first one that would end off it is stretched to the next tick).

    Args:
        ratios: Gear ratios a2, a3 of the controller's model.
        target: θ* = (θ1*, θ2*, θ3*) [rad].
        T_correct: Duration of each correction [s], > 0.
        ki: Integral gain of the corrections' aim on θ2, θ3 [-], 0 ≤ ki ≤ 1.
        d_max: Largest pre-move of φ a correction considers [rad].
        tolerance: The dead-band [rad] (module doc, "Holding"); 0: correct while it helps.
        rate_max: Largest chained input rate of a correction segment (:func:`correction`).
    """

    ratios: GearRatios
    target: tuple[float, float, float]
    T_correct: float = 0.5
    ki: float = 0.5
    d_max: float = 0.3
    tolerance: float = 0.0
    rate_max: float = float("inf")
    corrections: int = field(init=False, default=0)
    """Corrections started so far."""
    starts: list[float] = field(init=False, default_factory=list)
    """When each correction started [s] (``len(starts) == corrections``)."""
    _star: list[float] = field(init=False, repr=False)
    _bias: list[float] = field(init=False, repr=False)
    _last_err: list[float] = field(init=False, repr=False)
    _holding: bool = field(init=False, default=False, repr=False)
    _band: float = field(init=False, default=0.0, repr=False)
    _err_before: float = field(init=False, default=math.inf, repr=False)
    _strikes: int = field(init=False, default=0, repr=False)
    _corr: Correction | None = field(init=False, default=None, repr=False)
    _t_corr: float = field(init=False, default=0.0, repr=False)
    _started: bool = field(init=False, default=False, repr=False)
    chart: ArmChart = field(init=False, repr=False)
    """For ζr from the chained inputs (which do not depend on the chart's φ target)."""

    def __post_init__(self) -> None:
        if not (self.T_correct > 0):
            raise ControllerSetupError(f"T_correct = {self.T_correct!r}: must be > 0")
        if not (0.0 <= self.ki <= 1.0):
            raise ControllerSetupError(f"ki = {self.ki!r}: allowed is 0 <= ki <= 1")
        self._star = chained_from_joint((*self.target, 0.0), self.ratios)
        self._bias = [0.0, 0.0, 0.0, 0.0]
        self._last_err = [0.0, 0.0, 0.0, 0.0]
        self.chart = ArmChart(self.ratios, (*self.target, 0.0))

    @property
    def started(self) -> bool:
        """Whether :meth:`at_step` has run (the first law is over)."""
        return self._started

    def at_step(self, t: float, q: Vec) -> bool:
        """Plan the next correction from the measured q when the last one has ended (or hold
        within ``tolerance``). True when ζr's law changed.
        """
        if self._corr is not None and t < self._t_corr + self._corr.T * (1.0 - 1e-9):
            return False
        first, self._started = not self._started, True
        err = max_joint_error(q, self.target)
        if self._corr is not None:  # a correction ended: count it if it did not help
            self._strikes = self._strikes + 1 if err > IMPROVE * self._err_before else 0
        if self._corr is not None and self._strikes >= STRIKES:
            self._band = max(self._band, err)  # at the corrections' floor: hold here
        band = max(self.tolerance, self._band) * (RESUME if self._holding else 1.0)
        if err <= band:  # in the dead-band: hold, the integral frozen
            changed = self._corr is not None or first
            self._corr, self._holding = None, True
            return changed
        self._holding, self._err_before = False, err
        z = chained_from_joint(q, self.ratios)
        if self.corrections:  # conditional integral action on z3, z4 (θ2, θ3), module doc
            for i in (2, 3):
                e = self._star[i] - z[i]
                if e * self._last_err[i] > 0.0:  # the same sign twice: a bias, not a swing
                    self._bias[i] += self.ki * e
                self._last_err[i] = e
        aim = [s + b for s, b in zip(self._star, self._bias, strict=True)]
        corr = correction(z, aim, self.T_correct, self.d_max, self.rate_max)
        end = math.ceil((t + corr.T) / self.T_correct - 1e-6) * self.T_correct
        if end - t - corr.T > 1e-6:  # stretched to end on the correction clock (class doc)
            k = (end - t) / corr.T
            corr = Correction(tuple((T * k, d1, d2) for T, d1, d2 in corr.segments))
        self._corr = corr
        self._t_corr = t
        self.corrections += 1
        self.starts.append(float(t))
        return True

    def _inputs(self, t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        if self._corr is None:
            return (0.0, 0.0), (0.0, 0.0)
        return self._corr.inputs(t - self._t_corr)

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The correction's ζr at q (0 while the arm holds)."""
        if self._corr is None:
            return 0.0, 0.0
        return self.chart.zeta_from_inputs(q, self._inputs(t)[0])

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the correction at q (0 while the arm holds)."""
        if self._corr is None:
            return (0.0, 0.0), (0.0, 0.0)
        w, wdot = self._inputs(t)
        return inputs_reference(self.chart, q, w, wdot, zeta)


@dataclass
class CorrectingNCS(PartController):
    """The NCS plan to θ*, then correcting plans from the measured state (module doc).

    Args:
        q0: Arm configuration (θ1, θ2, θ3, φ) at t = 0.
        phi_target: φ at the end of the first plan [rad], ≠ φ(0).
        T: Horizon of the first plan [s].
        corrector: The corrections after it (its ratios and θ* are the plan's too).
    """

    q0: tuple[float, float, float, float]
    phi_target: float
    T: float
    corrector: Corrector
    _plan: NCSPolynomial = field(init=False, repr=False)

    def __post_init__(self) -> None:
        c = self.corrector
        chart = ArmChart(c.ratios, (*c.target, self.phi_target))
        self._plan = NCSPolynomial(chart, tuple(self.q0), self.T, "smooth")

    @property
    def corrections(self) -> int:
        """Corrections started so far."""
        return self.corrector.corrections

    def events(self) -> dict[str, list[float]]:
        """The first plan's end (once the run is past it) and each correction's start [s]."""
        if not self.corrector.started:
            return {}
        return {"plan_end_s": [self.T], "correction_start_s": list(self.corrector.starts)}

    def at_step(self, t: float, q: Vec) -> bool:
        """After the first plan, the corrector's (:meth:`Corrector.at_step`)."""
        if t < self.T * (1.0 - 1e-9):
            return False
        return self.corrector.at_step(t, q)

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The NCS plan's ζr until T, then the corrector's."""
        if t < self.T or not self.corrector.started:
            return self._plan.zeta_ref(t, q)
        return self.corrector.zeta_ref(t, q)

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r): the NCS plan's until T, then the corrector's."""
        if t < self.T or not self.corrector.started:
            return self._plan.reference(t, q, zeta)
        return self.corrector.reference(t, q, zeta)
