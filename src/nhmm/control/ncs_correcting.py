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
from typing import ClassVar

import numpy as np

from nhmm.compiled import jitable
from nhmm.control import law_numbers
from nhmm.control.correction_plan import Correction, correction, segments_inputs
from nhmm.control.kernel_part import KernelPart
from nhmm.control.law_numbers import CHANGED, PLAN, SAME
from nhmm.control.ncs_plan_kernel import arm_q, open_loop_du, open_loop_u
from nhmm.control.ncs_polynomial import NCSPolynomial
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios, chained_from_joint

RESUME = 2.0
"""Hysteresis: a held arm is corrected again beyond RESUME × its band (module doc)."""
IMPROVE = 0.5
"""A correction ending above IMPROVE × its starting error did not help (module doc)."""
STRIKES = 1
"""Corrections in a row that do not help before the corrector holds (module doc)."""

# The corrector's numbers and state in p, from its offset c (Corrector.numbers):
TH, TOL, STARTED, ACTIVE, HOLDING, BAND, ERR0, STRIKE, T0, DUR, NSEG, SEG = (
    0, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13,
)  # fmt: skip
"""θ* (3), the dead-band; started, a correction active, holding, the floor's band, the
last correction's starting error, strikes, its start [s], its duration [s], its segments'
count and from SEG its segments (duration, Δz1, Δz2; at most 4)."""
SIZE = SEG + 12
"""The corrector's length in p."""


@jitable
def corrector_at_step(p: np.ndarray, c: int, t: float, x: np.ndarray) -> int:
    """The corrector's check at the measured chained state x (:meth:`Corrector.plan` makes
    the correction it asks for): SAME; CHANGED (hold); PLAN (a correction is due).
    """
    active = p[c + ACTIVE] != 0.0
    if active and t < p[c + T0] + p[c + DUR] * (1.0 - 1e-9):
        return SAME
    first = p[c + STARTED] == 0.0
    p[c + STARTED] = 1.0
    q = arm_q(p, x)
    err = max(abs(q[0] - p[c + TH]), abs(q[1] - p[c + TH + 1]), abs(q[2] - p[c + TH + 2]))
    if active:  # a correction ended: count it if it did not help
        p[c + STRIKE] = p[c + STRIKE] + 1.0 if err > IMPROVE * p[c + ERR0] else 0.0
        if p[c + STRIKE] >= STRIKES:  # at the corrections' floor: hold here
            p[c + BAND] = max(p[c + BAND], err)
    band = max(p[c + TOL], p[c + BAND]) * (RESUME if p[c + HOLDING] != 0.0 else 1.0)
    if err <= band:  # in the dead-band: hold, the integral frozen
        p[c + ACTIVE], p[c + HOLDING] = 0.0, 1.0
        return CHANGED if active or first else SAME
    p[c + HOLDING], p[c + ERR0] = 0.0, err
    return PLAN


@jitable
def corrector_inputs(p: np.ndarray, c: int, t: float) -> tuple:
    """(u1, u2, u̇1, u̇2) of the active correction at t (0 while the arm holds)."""
    if p[c + ACTIVE] == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    return segments_inputs(p, c + SEG, int(p[c + NSEG]), t - p[c + T0])


@dataclass
class Corrector:
    """Correcting plans from the measured state toward θ*, with integral action (module doc).

    The phase after a first law (an NCS plan, or Astolfi's feedback): its state lives in
    the law's array p from an offset c (:meth:`numbers`; :data:`SIZE` long), its check
    is :func:`corrector_at_step` and its inputs :func:`corrector_inputs`, both in the
    law's kernel; :meth:`plan` makes the correction the check asks for (in Python: a search
    over the pre-move). Corrections end on a clock of period T_correct from t = 0 (a first
    one that would end off it is stretched to the next tick).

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
    """When each correction started [s] (``len(starts) == corrections``; every start is a
    :meth:`plan`, made in Python, so the list needs no capacity in p)."""
    _star: list[float] = field(init=False, repr=False)
    _bias: list[float] = field(init=False, repr=False)
    _last_err: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.T_correct > 0):
            raise ControllerSetupError(f"T_correct = {self.T_correct!r}: must be > 0")
        if not (0.0 <= self.ki <= 1.0):
            raise ControllerSetupError(f"ki = {self.ki!r}: allowed is 0 <= ki <= 1")
        self._star = chained_from_joint((*self.target, 0.0), self.ratios)
        self._bias = [0.0, 0.0, 0.0, 0.0]
        self._last_err = [0.0, 0.0, 0.0, 0.0]

    def numbers(self) -> list[float]:
        """The corrector's initial numbers and state in p (:data:`SIZE` of them)."""
        out = [0.0] * SIZE
        out[TH : TH + 3], out[TOL], out[ERR0] = self.target, self.tolerance, math.inf
        return out

    def plan(self, p: np.ndarray, c: int, t: float, q: np.ndarray) -> None:
        """Write the next correction, from the measured arm configuration q at t, into p
        from c (:func:`corrector_at_step` asked for it).
        """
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
        segs = [v for s in corr.segments for v in s]
        p[c + SEG : c + SEG + len(segs)] = segs
        p[c + NSEG], p[c + T0], p[c + DUR], p[c + ACTIVE] = len(corr.segments), t, corr.T, 1.0
        self.corrections += 1
        self.starts.append(float(t))


PLAN_T, CORR = 0, 1
"""In p from the law's offset o: the first plan's horizon T; from o + CORR the corrector,
then from o + CORR + SIZE the plan's numbers (:func:`~.ncs_plan_kernel.ncs_plan`)."""


@jitable
def ncs_correcting_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """The NCS plan's inputs until T (:func:`~.ncs_plan_kernel.open_loop_u`), then the
    corrector's.
    """
    o = int(p[2])
    c = o + CORR
    if t < p[o + PLAN_T] or p[c + STARTED] == 0.0:
        return open_loop_u(p, c + SIZE, t, x)
    u1, u2, _, _ = corrector_inputs(p, c, t)
    return u1, u2


@jitable
def ncs_correcting_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """The rates of :func:`ncs_correcting_u` along ẋ = ``xd``."""
    o = int(p[2])
    c = o + CORR
    if t < p[o + PLAN_T] or p[c + STARTED] == 0.0:
        return open_loop_du(p, c + SIZE, t, x, xd)
    _, _, u1d, u2d = corrector_inputs(p, c, t)
    return u1d, u2d


@jitable
def ncs_correcting_at_step(p: np.ndarray, t: float, x: np.ndarray) -> int:
    """After the first plan, the corrector's check (:func:`corrector_at_step`)."""
    o = int(p[2])
    if t < p[o + PLAN_T] * (1.0 - 1e-9):
        return SAME
    return corrector_at_step(p, o + CORR, t, x)


@dataclass
class CorrectingNCS(KernelPart):
    """The NCS plan to θ*, then correcting plans from the measured state (module doc); its
    step is :func:`ncs_correcting_u`, :func:`ncs_correcting_du` and
    :func:`ncs_correcting_at_step` (:mod:`nhmm.control.law_kernels`).

    Args:
        q0: Arm configuration (θ1, θ2, θ3, φ) at t = 0.
        phi_target: φ at the end of the first plan [rad], ≠ φ(0).
        T: Horizon of the first plan [s].
        corrector: The corrections after it (its ratios and θ* are the plan's too).
    """

    kernel_kind: ClassVar[int] = law_numbers.NCS_CORRECTING
    """The law's number (:mod:`nhmm.control.law_numbers`)."""
    kernel_replans: ClassVar[bool] = True
    """Its check (:func:`ncs_correcting_at_step`) is in the kernel."""

    q0: tuple[float, float, float, float]
    phi_target: float
    T: float
    corrector: Corrector

    def __post_init__(self) -> None:
        c = self.corrector
        chart = ArmChart(c.ratios, (*c.target, self.phi_target))
        plan = NCSPolynomial(chart, tuple(self.q0), self.T, "smooth").compiled()
        assert plan is not None  # an arm plan always compiles
        self.set_params(chart, [self.T, *c.numbers(), *plan[1]])

    @property
    def corrections(self) -> int:
        """Corrections started so far."""
        return self.corrector.corrections

    def events(self) -> dict[str, list[float]]:
        """The first plan's end (once the run is past it) and each correction's start [s]."""
        if self.p[int(self.p[2]) + CORR + STARTED] == 0.0:
            return {}
        return {"plan_end_s": [self.T], "correction_start_s": list(self.corrector.starts)}

    def plan(self, t: float, q: np.ndarray) -> None:
        """The correction due at (t, q) (:meth:`Corrector.plan`)."""
        self.corrector.plan(self.p, int(self.p[2]) + CORR, t, q)
