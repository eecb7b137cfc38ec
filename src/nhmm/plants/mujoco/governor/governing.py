"""The mujoco plant's side of the governor (:mod:`nhmm.control.governor`): at each control
step, the λ̇ whose exact-linearization torque keeps the motors and the contacts inside
their margins (:mod:`.traction`), and the start λ(0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import mujoco
import numpy as np

from nhmm.control.dynamic import ExactLinearization, Starred
from nhmm.control.governor import GovernedController
from nhmm.control.retiming import SEARCH_ITERATIONS
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.plants.mujoco.governor.search import decide, lag_ahead
from nhmm.plants.mujoco.governor.traction import Margins, TractionLimits
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.rolling import Contacts
from nhmm.plants.mujoco.servo import Motors
from nhmm.plants.mujoco.slip import SlipMeter
from nhmm.state import Z

if TYPE_CHECKING:  # it imports nothing of this package's governor
    from nhmm.plants.mujoco.compiled.slip import CompiledSlipMeter


class GovernedPlant(Protocol):
    """The parts of a mujoco plant the governor reads (:class:`.stepper.StepPlant` has them).

    Its model, data, indices, gear ratios, motors, exact linearization, active ζ and
    slip meter, as :class:`.plant.MujocoPlant` names them.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    index: ModelIndex
    ratios: GearRatios
    motors: Motors
    dynamic: ExactLinearization | None
    active: list[Z]
    slip: SlipMeter | CompiledSlipMeter

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        ...

    def read_zeta(self) -> np.ndarray:
        """ζ (4,) of the current state."""
        ...

    def starred(self, zeta: np.ndarray) -> Starred:
        """The starred terms along ``zeta`` at the current state."""
        ...

    def reset(self, q0: np.ndarray, zeta0: np.ndarray | None = None) -> None:
        """Start afresh at q0 (8,) with ζ0 (4,) (default 0)."""
        ...


class Governing:
    """Chooses λ̇ for a governed controller on a mujoco plant (module doc).

    Args:
        plant: The plant (its model, data, motors and exact linearization).
        margins: The torque, friction and cruise margins.
    """

    def __init__(self, plant: GovernedPlant, margins: Margins) -> None:
        self.p = plant
        self.margins = margins
        self._tr: TractionLimits | None = None

    def _bounds(
        self,
        gov: GovernedController,
        q: np.ndarray,
        z: np.ndarray,
        zr: np.ndarray,
        dt: float,
        tr: TractionLimits,
    ) -> tuple[float, float, float, float]:
        """λ̇'s bounds [lo, hi], the λ̇ that holds λ (0, clipped; the chord made exact
        there) and the braking target ahead of a known jump
        (:meth:`GovernedController.rate_bounds`).
        """
        lo, hi, brake = gov.rate_bounds(self.p.t, self._ahead(gov, q, z, zr), dt)
        hold = min(max(0.0, lo), hi)
        if hold != 0.0:
            tr.chord(hold)  # the chord is exact at its ends
        return lo, hi, hold, brake

    def torque(
        self, gov: GovernedController, s: Starred, q: np.ndarray, z: np.ndarray, dt: float
    ) -> np.ndarray:
        """Choose λ̇ for this control step within the margins; its torque τ₀ + λ̇ τ₁.

        λ grows (the largest feasible λ̇) only while holding it keeps the cruise margins;
        else the feasible λ̇ nearest to holding. Growing whenever the step allows it would,
        where the law decelerates, spend now the reserve a later braking needs (λ ≤ 1).
        The target is checked by an exact solve of the contact forces; when it does not fit
        and holding does, the limit between them is found by regula falsi on exact solves
        (the forces are far from affine in τ); when holding does not fit either, by a
        golden-section search of the exact excess within :data:`.search.SEARCH_SPAN` of them. With
        λ = 1 and the last step well inside the limits (:meth:`_cruising`) nothing is
        solved: λ̇ = 0, the ungoverned law.
        """
        if gov.jump_due[0]:  # the law jumped during the last step: meet the robot there
            zr = gov.terms(self.p.t, q, z)[0]
            act = self.p.active
            # the motion left to the clock's parts: ζ less the other parts' command
            moving = z - gov.fixed(self.p.t, q, z)[0]
            gov.reproject(self.p.t, zr[act], moving[act], s.Q)
        zr, tau0, tau1 = self._torque_line(gov, s, q, z)
        if self._cruising(gov, q):  # λ = 1 well inside the limits: the ungoverned law
            if np.all(np.abs(tau0) <= self.cruise_limits()[0]):
                gov.start_step(self.p.t, 0.0)
                return tau0
        tr = self._limits_along(tau0, tau1)

        def exact(lam_dot: float) -> float:
            tr.chord(lam_dot)
            return tr.excess()(lam_dot)

        if gov.brake_matters(self.p.t, q):  # learn how hard λ can brake
            gov.adapt_brake(lambda ld: exact(ld) <= 0.0)
        lo, hi, hold, brake = self._bounds(gov, q, z, zr, dt, tr)
        grow = tr.excess(self.margins.cruise)(hold) <= 0.0
        problem = exact if tr.active else tr.excess()
        lam_dot = decide(problem, tr.active, lo, hi, hold, brake, grow, SEARCH_ITERATIONS)
        gov.start_step(self.p.t, lam_dot)
        return tau0 + lam_dot * tau1

    @staticmethod
    def _start_zeta(gov: GovernedController, q0: np.ndarray, zeta0_ref: np.ndarray) -> np.ndarray:
        """ζ(0) at the clock's λ(0): λ(0) ζr(0) on the parts on the clock, the others' own
        command ζf(0) (``zeta0_ref``: ζr(0) at λ = 1).
        """
        if gov.all_parts:
            return gov.clock.lam0 * zeta0_ref
        return np.asarray(gov.zeta_ref(0.0, q0))

    def _cruising(self, gov: GovernedController, q: np.ndarray) -> bool:
        """λ is 1 (it cannot grow), no jump is near, and the contacts used at most the cruise
        margin in the last measured step: then λ̇ = 0 without solving (the forces move
        little in a control step away from a jump; a step that breaks this is seen in the
        next measurement, and the full search runs from there).
        """
        if gov.clock.at(self.p.t)[1] < 1.0 or gov.jump_due[0] or gov.brake_matters(self.p.t, q):
            return False
        last = self.p.slip.last
        use = max(last.get("wheel_friction_use", 1.0), last.get("gear_friction_use", 0.0))
        if not self.p.index.has_platform:
            use = last.get("gear_friction_use", 1.0)
        return use <= self.cruise_limits()[1]

    def cruise_limits(self) -> tuple[np.ndarray, float]:
        """The cruise's torque room [N m] per motor, shape (motors,), and its limit of the
        friction use: the cruise fraction of the margins (:meth:`torque`).
        """
        m = self.margins
        return m.cruise * m.torque * self._limits().range, m.cruise * m.friction

    def ranges(self) -> np.ndarray:
        """Each motor's torque range [N m] (the smaller |ctrlrange| end), shape (motors,)."""
        return self._limits().range

    def _ahead(
        self, gov: GovernedController, q: np.ndarray, z: np.ndarray, zr: np.ndarray
    ) -> np.ndarray:
        """Where the robot will be once its lag behind the command ζf + λ ζr has decayed
        (:func:`.search.lag_ahead`). A jump ahead is timed from there.
        """
        assert self.p.dynamic is not None
        zg = gov.fixed(self.p.t, q, z)[0] + gov.clock.at(self.p.t)[1] * zr
        r = self.p.ratios
        return lag_ahead(np.asarray(q, dtype=float), z, zg, r.a2, r.a3, self.p.dynamic.Km)

    def _torque_line(
        self, gov: GovernedController, s: Starred, q: np.ndarray, z: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ζr at (s(t), q), and τ₀, τ₁ of the control step: τ(λ̇) = τ₀ + λ̇ τ₁
        (:mod:`nhmm.control.governor`).
        """
        assert self.p.dynamic is not None
        a = self.p.active
        zr, cmd, cmd_dot = gov.line(self.p.t, q, z)
        tau0 = self.p.dynamic.torque(s, z[a], cmd[a], cmd_dot[a])
        return zr, tau0, np.linalg.solve(s.B, s.Q @ zr[a])

    def _limits_along(self, tau0: np.ndarray, tau1: np.ndarray) -> TractionLimits:
        """The step's limits along τ₀ + λ̇ τ₁, the forces at λ̇ = 0 solved (:mod:`.traction`)."""
        tr = self._limits()
        tr.begin(self.p.data, Contacts.of(self.p.data), tau0, tau1)
        return tr

    def _limits(self) -> TractionLimits:
        """The step's limits (made once; they follow the plant's current slip meter)."""
        if self._tr is None:
            self._tr = TractionLimits(
                self.p.model, self.p.motors.actuators, self.p.slip, self.margins
            )
        self._tr.meter = self.p.slip  # reset_slip makes a new meter
        return self._tr

    def start(
        self,
        gov: GovernedController,
        q0: np.ndarray,
        zeta0_ref: np.ndarray | None,
        dt: float,
        iterations: int = 30,
    ) -> float:
        """Reset to q0 with the largest λ(0) in [λ_min, ``lam_start``] whose first control
        step, holding λ, keeps the cruise margins (bisection; ζ(0) = λ(0) ζr(0) on the
        clock's parts when ``zeta0_ref`` is given, else rest), and no higher than the
        braking ahead of a known jump allows.

        A run that starts at the law's own reference may start faster than the floor can
        brake it to the law's path: no later λ̇ could help (it would need λ > 1), so the
        governor chooses the start. Returns λ(0).
        """
        assert gov.limits is not None

        def fits(lam0: float) -> bool:
            gov.clock.lam0, gov.clock.lam_dot = lam0, 0.0
            self.p.reset(q0, None if zeta0_ref is None else self._start_zeta(gov, q0, zeta0_ref))
            z = self.p.read_zeta()
            zr, tau0, tau1 = self._torque_line(gov, self.p.starred(z), q0, z)
            tr = self._limits_along(tau0, tau1)
            hold = self._bounds(gov, q0, z, zr, dt, tr)[2]
            return tr.excess(self.margins.cruise)(hold) <= 0.0

        lo, hi = gov.limits.lam_min, gov.limits.lam_start
        if not fits(hi):
            for _ in range(iterations):
                mid = 0.5 * (lo + hi)
                if fits(mid):
                    lo = mid
                else:
                    hi = mid
            hi = lo
            fits(hi)
        if gov.brake_matters(self.p.t, q0):  # a jump ahead: how hard can λ brake?
            z = self.p.read_zeta()
            tr = self._limits_along(*self._torque_line(gov, self.p.starred(z), q0, z)[1:])
            b_lo, b_hi = 0.0, gov.limits.brake
            for _ in range(iterations):
                mid = 0.5 * (b_lo + b_hi)
                tr.chord(-mid)
                if tr.excess()(-mid) <= 0.0:
                    b_lo = mid
                else:
                    b_hi = mid
            gov.brake_estimate[0] = max(b_lo, 0.01 * gov.limits.brake)
        cap = hi + gov.rate_bounds(self.p.t, q0, dt)[2] * dt  # ahead of a known jump
        if cap < hi:
            hi = max(cap, gov.limits.lam_min)
            fits(hi)
        return hi
