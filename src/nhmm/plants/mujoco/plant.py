r"""The ``mujoco`` plant: full MuJoCo physics, rolling enforced by contacts only.

Wheels roll on the floor and the gear balls on their wheels through frictional contacts
(elliptic cones, impratio 10, NoSlip); the gear trains are joint equalities. Nothing
assumes rolling: slip and constraint violation are measured once per control step
(:mod:`.slip`). A control step of ``dt`` is k = dt / h physics steps with the command
held: the exact linearization's torque (paper §6; governed by :mod:`.governor`) or, with
``dynamic=None``, a PI servo per motor (:mod:`.servo`); each physics step restores the
J̇q̇ term of the rolling contacts (:mod:`.rolling`). Its :class:`.stepper.Stepper` is the
compiled path or the reference; whole stretches run natively where the run allows it.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.dynamic import ExactLinearization, Starred, actuator_moments
from nhmm.control.governor import GovernedController
from nhmm.errors import NhmmError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import ModelScales, Parts, RobotModel, build_model
from nhmm.plants.base import Plant, RunLog
from nhmm.plants.mujoco.admissible import AdmissibleVelocities
from nhmm.plants.mujoco.compiled.slip import CompiledSlipMeter
from nhmm.plants.mujoco.compiled.state import FastConfiguration
from nhmm.plants.mujoco.compiled.step_kernels import StepKernels, kernels
from nhmm.plants.mujoco.configuration import Configuration
from nhmm.plants.mujoco.divergence import unstable_count
from nhmm.plants.mujoco.governor.governing import Governing
from nhmm.plants.mujoco.governor.traction import Margins
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.native.group import NativeGroup, run_natively
from nhmm.plants.mujoco.reference.step import ReferenceStep
from nhmm.plants.mujoco.sensing import Sensing
from nhmm.plants.mujoco.servo import Motors
from nhmm.plants.mujoco.settings import ARM_FEEDBACK, ServoGains, apply_timestep, substeps
from nhmm.plants.mujoco.slip import SlipMeter
from nhmm.plants.mujoco.stepper import Stepper
from nhmm.state import NZETA, Z


class MujocoPlant(Plant):
    """Full MuJoCo simulation of the robot (or of one part).

    Args:
        ratios: Gear ratios a2, a3 of the arm's trains.
        parts: Which parts the model holds.
        servo: PI gains of the velocity servo (used when ``dynamic`` is None).
        compensate: Restore the J̇q̇ term of the rolling contacts.
        dynamic: The exact-linearization controller; None drives the motors by the servo.
        arm_feedback: Where the arm's controller reads θ2, θ3 (:data:`ARM_FEEDBACK`).
        timestep: Physics step [s]; None keeps the model's 0.5 ms.
        scales: The model off its nominal values (:class:`nhmm.model.ModelScales`).
        sensing: Encoder noise and command delay (:class:`.sensing.Sensing`); None: exact.
        margins: The governor's torque and friction margins (:mod:`.governor.traction`), used when
            the controller is a governed one with limits.
        compiled: The per-step arithmetic in numba kernels (:mod:`.compiled.step_kernels`); None: if
            they load and ``NHMM_COMPILED`` is not 0; False: the reference (NumPy) path.
    """

    name = "mujoco"

    def __init__(
        self,
        ratios: GearRatios,
        parts: Parts = Parts.BOTH,
        *,
        servo: ServoGains | None = None,
        compensate: bool = True,
        dynamic: ExactLinearization | None = None,
        arm_feedback: str = "joints",
        timestep: float | None = None,
        scales: ModelScales | None = None,
        sensing: Sensing | None = None,
        margins: Margins | None = None,
        compiled: bool | None = None,
    ) -> None:
        if arm_feedback not in ARM_FEEDBACK:
            raise NhmmError(f"arm_feedback {arm_feedback!r}: allowed are {list(ARM_FEEDBACK)}")
        self.arm_feedback = arm_feedback
        self.sensing = sensing or Sensing()
        self.ratios = ratios
        self.robot = build_model(parts, ratios, scales)
        self.model = self.robot.model
        apply_timestep(self.model, timestep, (scales or ModelScales()).train_stiffness)
        self.data = mujoco.MjData(self.model)
        self.index = ModelIndex(self.robot)
        self.compensate = compensate
        self.dynamic = dynamic
        self.active = ([Z.V, Z.OMEGA] if self.index.has_platform else []) + (
            [Z.ETA1, Z.ETA2] if self.index.has_arm else []
        )
        """The auxiliary velocities this model has, in the order of its motors."""
        self._elliptic = self.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self.motors = Motors(self.model, self.index, servo or ServoGains())
        self.admissible = AdmissibleVelocities(self.model, self.index, ratios)
        self.B = actuator_moments(self.model, self.data, self.motors.actuators)
        """Actuator moments of the motors, shape (nv, motors) (constant: joint transmissions)."""
        k = kernels(compiled)
        self.step_kernels = fast = StepKernels(self, k) if k is not None else None
        """The compiled path (:mod:`.compiled.step_kernels`); None: the reference path."""
        self.stepper: Stepper = fast or ReferenceStep(self.model, self.index)
        """Takes the physics steps: the compiled path or the reference (:mod:`.reference.step`)."""
        c = (self.model, self.index, ratios, self.data)
        self.configuration = (
            FastConfiguration(*c).bind(fast.k, fast.par) if fast else Configuration(*c)
        )
        self.reset_slip()
        self._actuator_names = [self.model.actuator(i).name for i in range(self.model.nu)]
        self.unstable = unstable_count(self.data)
        """MuJoCo's diverged-state warnings at the last reset (one more stops the run)."""
        self.governing = Governing(self, margins or Margins())
        """The governor's side of the plant: its limits and λ̇ (:mod:`.governor.governing`)."""
        self.native_run: tuple[RunLog, NativeGroup] | None = None
        """The log the native path last ran for, and its group (:func:`.run_natively`)."""

    def reset(self, q0: np.ndarray, zeta0: np.ndarray | None = None) -> None:
        """Start afresh at q0 with ζ0 (default 0), its slip metrics, servo and sensing."""
        self.set_state(q0, np.zeros(NZETA) if zeta0 is None else np.asarray(zeta0, dtype=float))
        self.reset_slip()
        self.stepper.reset()
        self.motors.reset()
        self.sensing.reset()

    def reset_slip(self) -> None:
        """Start the slip metrics afresh (e.g. after a transient a test ignores)."""
        meter = self.stepper.slip_meter(self.index, self._elliptic)
        self.slip: SlipMeter | CompiledSlipMeter = meter

    def set_state(self, q: np.ndarray, zeta: np.ndarray) -> None:
        """Set a consistent state: every gear wheel and ball agreeing with q, and q̇ = G(q) ζ."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.set_qpos(q)
        mujoco.mj_kinematics(m, d)
        d.qvel[:] = self.G() @ zeta
        mujoco.mj_forward(m, d)
        self.unstable = unstable_count(d)

    def set_qpos(self, q: np.ndarray) -> None:
        """Write configuration q (8,) into qpos (:meth:`Configuration.write_qpos`)."""
        self.configuration.write_qpos(self.data, q)

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (xpos, xquat) of q (overwrites the state: for a model that poses)."""
        self.set_qpos(q)
        return self.body_poses()

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (xpos, xquat without the world body) of the current qpos."""
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.xpos[1:].copy(), self.data.xquat[1:].copy()

    @property
    def robot_model(self) -> RobotModel:
        """The MuJoCo model built for the robot."""
        return self.robot

    def mj_state(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """The model and data, kinematics brought up to date (for viewers)."""
        mujoco.mj_kinematics(self.model, self.data)
        return self.model, self.data

    def torques(self) -> dict[str, float]:
        """Motor torques [N m] applied over the last step, by actuator name."""
        return dict(zip(self._actuator_names, self.data.actuator_force.tolist(), strict=True))

    def torque_values(self) -> np.ndarray:
        """Actuator forces [N m] of the last step, shape (nu,)."""
        return self.data.actuator_force.copy()

    def observe(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """(q, ζ, the controller's q) of the current state."""
        q, z = self.configuration.read_q_zeta(self.data)
        if self.arm_feedback == "joints" and self.sensing.exact:
            return q, z, q
        return q, z, self.q_feedback

    def slip_summary(self) -> dict[str, float]:
        """The slip metrics since the last reset (:meth:`.slip.SlipMeter.summary`)."""
        return self.slip.summary()

    def slip_now(self) -> dict[str, float]:
        """The slip metrics of the last measured step."""
        return dict(self.slip.last)

    def read_q(self) -> np.ndarray:
        """Configuration q (8,) of the current state."""
        return self.configuration.read_q(self.data)

    @property
    def q_feedback(self) -> np.ndarray:
        """What the kinematic controller is given, through the encoders (:mod:`.sensing`): q,
        θ2, θ3 read at the joints (``"joints"``) or at the gear wheels (``"gear_wheels"``: off
        by the trains' deflection), θ2 = −a2 · (gear 1 sin-wheel), θ3 = −a3 · (gear 2 sin-wheel).
        """
        q = self.configuration.q_feedback(self.data, self.arm_feedback)
        return self.sensing.read(self.t, q, self.index.has_arm)

    def read_zeta(self) -> np.ndarray:
        """ζ from qpos and qvel alone (valid after mj_step2 too, when xmat is a step old)."""
        return self.configuration.read_zeta(self.data)

    def G(self) -> np.ndarray:
        """Admissible velocity basis at the current state, shape (nv, 4): q̇ = G ζ."""
        return self.admissible.G_and_Gdot(self.data, None)[0]

    def Gdot_zeta(self, zeta: np.ndarray) -> np.ndarray:
        """Ġ ζ at the current state along q̇ = G ζ, shape (nv,)."""
        return self.admissible.G_and_Gdot(self.data, zeta)[1]

    def G_and_Gdot(self, zeta: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """(G, Ġζ) at the current state in one pass."""
        return self.admissible.G_and_Gdot(self.data, zeta)

    def starred(self, zeta: np.ndarray) -> Starred:
        """Q*, B*, C*ζ + D* over the active ζ at the current state (after mj_step1/forward)."""
        return self.stepper.starred_terms(self, zeta)

    def substeps(self, dt: float) -> int:
        """Physics steps per control step ``dt`` [s] (:func:`.settings.substeps`)."""
        return substeps(self.model.opt.timestep, dt)

    def check_step(self, dt: float) -> None:
        """Raise if ``dt`` [s] is not a whole number of physics steps."""
        self.substeps(dt)

    def physics_step(self, rate_ref: np.ndarray, *, measure: bool = True) -> None:
        """One MuJoCo step under the PI servo on motor rates ``rate_ref``."""
        h = self.model.opt.timestep
        self.advance(lambda: self.motors.servo(self.data, rate_ref, h), measure)

    def advance(self, control: Callable[[], None] | None, measure: bool = True) -> None:
        """One MuJoCo step: J̇q̇ compensation and ``control`` (which sets ``ctrl``) between
        mj_step1 and mj_step2; then, if ``measure``, the slip metrics of the step.

        A step in which MuJoCo reset a diverged state (its clock went back) or flagged a bad value
        (read on measured and controlled steps, the clock on every step), or after which the
        platform tipped over (measured steps), raises :class:`SimulationError`.
        """
        self.stepper.advance(self, control, measure)

    def step(self, controller: RobotController, dt: float) -> None:
        """One control step: k = dt / h physics steps, the command held, slip sampled on one."""
        k = self.substeps(dt)
        if self.dynamic is None:
            zr = controller.zeta_ref(self.t, self.q_feedback)
            r = self.admissible.rolling_radius(self.data) if self.index.has_platform else None
            rates = self.sensing.command(self.motors.rates(np.asarray(zr), r))
            for i in range(k):
                self.physics_step(rates, measure=i == 0)
            return

        gov = controller if isinstance(controller, GovernedController) else None
        if gov is not None and gov.limits is None:
            gov = None  # a fixed λ: the controller is called as any other

        if (fast := self.step_kernels) is not None and gov is None and fast.fused(self, controller):
            return fast.fused_step(self, controller, k)
        self.advance(self.stepper.torque_step(self, controller, gov, dt), True)
        for _ in range(k - 1):
            self.advance(None, False)

    def why_not_native(self, controller: RobotController) -> str | None:
        """Why ``controller``'s run cannot take the native path; None: it can."""
        if self.step_kernels is None:
            return "the compiled path is off (NHMM_COMPILED=0) or cannot load"
        return self.step_kernels.why_not_native(self, controller)

    def run_steps(self, controller: RobotController, dt: float, n: int, log: RunLog) -> None:
        """:meth:`Plant.run_steps`: natively where it can (:func:`.native.group.run_natively`)."""
        if self.why_not_native(controller) is None:
            return run_natively(self, controller, n, log, dt)
        return super().run_steps(controller, dt, n, log)

    def start_governed(
        self, gov: GovernedController, q0: np.ndarray, zeta0_ref: np.ndarray | None, dt: float
    ) -> float:
        """Reset to q0 with the largest λ(0) the limits allow (:meth:`.Governing.start`)."""
        return self.governing.start(gov, q0, zeta0_ref, dt)

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    @property
    def q(self) -> np.ndarray:
        """Configuration q (8,)."""
        return self.read_q()

    @property
    def zeta(self) -> np.ndarray:
        """ζ (4,) of the current state."""
        return self.read_zeta()
