"""The scenario sections of the robot, the step, the plants and the run.

``[robot]``, ``[integration]``, ``[mujoco]`` (with ``[mujoco.servo]``), ``[perturbation]``,
``[dynamics]``, ``[governor]`` and ``[record]``: one pydantic model each, every key with
its type, range, default and description (:mod:`nhmm.scenario` assembles them with the
parts' sections; ``scenarios/README.md`` lists the keys).
"""

from __future__ import annotations

from typing import Annotated, Literal, TypeAlias

from pydantic import Field, StrictBool, StrictInt, model_validator

from nhmm.config_types import GAIN, Rng, StrictNum
from nhmm.config_types import StrictModel as _Strict
from nhmm.plants.mujoco.settings import MAX_TIMESTEP, MIN_TIMESTEP, ArmFeedback, ServoGains


class RobotConfig(_Strict):
    """The ``[robot]`` table: the arm's gear ratios."""

    a2: Annotated[StrictNum, Rng(1e-3, 1e3)] = Field(description="gear ratio to joint 2 [-]")
    a3: Annotated[StrictNum, Rng(1e-3, 1e3)] = Field(description="gear ratio to joint 3 [-]")


class IntegrationConfig(_Strict):
    """The ``[integration]`` table: the integration, control and log steps."""

    dt: Annotated[StrictNum, Rng(1e-6, 0.1)] = Field(description="integration / control step [s]")
    log_dt: Annotated[StrictNum, Rng(1e-6, 10.0)] | None = Field(
        default=None, description="logging interval [s], a whole multiple of dt; default dt"
    )
    control_dt: Annotated[StrictNum, Rng(1e-6, 0.1)] | None = Field(
        default=None,
        description="control step of the dynamic plants [s] (a whole multiple of their physics "
        "step); default dt. The kinematic plant always integrates with dt.",
    )


class ServoConfig(_Strict):
    """PI velocity servo of the mujoco plant: τ = kp e + ki ∫e, e the motor-rate error.

    Defaults from :class:`nhmm.plants.mujoco.settings.ServoGains`.
    """

    wheel_kp: GAIN = Field(default=ServoGains.wheel_kp, description="[N m s/rad]")
    wheel_ki: GAIN = Field(default=ServoGains.wheel_ki, description="[N m/rad]")
    joint1_kp: GAIN = Field(default=ServoGains.joint1_kp, description="[N m s/rad]")
    joint1_ki: GAIN = Field(default=ServoGains.joint1_ki, description="[N m/rad]")
    input_kp: GAIN = Field(default=ServoGains.input_kp, description="[N m s/rad]")
    input_ki: GAIN = Field(default=ServoGains.input_ki, description="[N m/rad]")


class MujocoConfig(_Strict):
    """Settings of the mujoco plant."""

    compensate_rolling: StrictBool = Field(
        default=True, description="restore the J̇q̇ term MuJoCo omits in contact rows"
    )
    timestep: Annotated[StrictNum, Rng(MIN_TIMESTEP, MAX_TIMESTEP)] | None = Field(
        default=None,
        description="physics step [s]; default the model's 0.5 ms. At most 1 ms: the contacts' "
        "and gear trains' solref time constant is 2 ms and MuJoCo needs two steps per time "
        "constant",
    )
    arm_feedback: ArmFeedback = Field(
        default="joints",
        description="where the arm's controller reads θ2, θ3: at the joints, or at the gear "
        "sin-wheels before the (compliant) gear trains",
    )
    servo: ServoConfig = ServoConfig()


SCALE: TypeAlias = Annotated[StrictNum, Rng(0.01, 100.0)]
"""A plant-only scale factor [-] (1: the model's value)."""
MU: TypeAlias = Annotated[StrictNum, Rng(0.0, 10.0)]
"""A sliding friction coefficient [-]."""


class PerturbationConfig(_Strict):
    """The simulated robot off the controllers' model (plant only; the laws keep ``[robot]``).

    Each plant applies what it has (:data:`nhmm.plants.APPLIES`): the ratios all three
    (the kinematic plant integrates with them, the ideal and mujoco plants build their
    model with them), the masses and the wheel radius the two dynamic plants, the trains'
    stiffness, the frictions, the torque limits, the encoders and the delay the mujoco
    plant only (the ideal plant has rigid
    trains, exact constraints, unclipped torques and integrates the continuous loop). The
    exact-linearization controller uses the plant's own M and G (it is computed from the
    simulated model), so these keys perturb the kinematic laws' model and the physics, not
    the torque law's.
    """

    a2: Annotated[StrictNum, Rng(1e-3, 1e3)] | None = Field(
        default=None, description="the plant's gear ratio to joint 2 [-]; default robot.a2"
    )
    a3: Annotated[StrictNum, Rng(1e-3, 1e3)] | None = Field(
        default=None, description="the plant's gear ratio to joint 3 [-]; default robot.a3"
    )
    train_stiffness: Annotated[StrictNum, Rng(0.01, 4.0)] = Field(
        default=1.0,
        description="scale of the gear trains' stiffness (solref time constant / sqrt(scale), "
        "damping ratio kept) [-]",
    )
    link_mass: SCALE = Field(default=1.0, description="scale of the arm links' mass and inertia")
    chassis_mass: SCALE = Field(default=1.0, description="scale of the chassis' mass and inertia")
    inertia: SCALE = Field(
        default=1.0, description="further scale of the links' and the chassis' inertia"
    )
    floor_friction: MU | None = Field(
        default=None, description="sliding μ of the wheels on the floor; default the model's 1"
    )
    gear_friction: MU | None = Field(
        default=None, description="sliding μ of the balls on the gear wheels; default 1"
    )
    torque_limit: SCALE = Field(default=1.0, description="scale of every motor's torque range")
    wheel_radius: Annotated[StrictNum, Rng(0.5, 2.0)] = Field(
        default=1.0, description="scale of the drive wheels' radius (casters follow) [-]"
    )
    encoder_noise: Annotated[StrictNum, Rng(0.0, 0.1)] = Field(
        default=0.0, description="standard deviation of the arm encoders' noise [rad]"
    )
    encoder_step: Annotated[StrictNum, Rng(0.0, 0.1)] = Field(
        default=0.0, description="quantization step of the arm encoders [rad]; 0: none"
    )
    control_delay: Annotated[StrictInt, Field(ge=0, le=100)] = Field(
        default=0, description="control steps between a command's computation and its use"
    )
    noise_seed: Annotated[StrictInt, Field(ge=0, le=2**63 - 1)] = Field(
        default=0, description="seed of the encoder noise"
    )

    @property
    def is_nominal(self) -> bool:
        """No parameter is off its nominal value."""
        return self == PerturbationConfig()


class DynamicsConfig(_Strict):
    """The torque-level controller of the dynamic plants (ideal, mujoco)."""

    controller: Literal["exact_linearization", "servo"] = Field(
        default="exact_linearization",
        description="exact linearization (paper §6), or the mujoco plant's PI velocity servo",
    )
    Km: Annotated[StrictNum, Rng(1e-3, 1e4)] = Field(
        default=200.0, description="exact-linearization gain [1/s]"
    )
    start_at_reference: StrictBool = Field(
        default=True, description="start with ζ(0) = ζr(0) rather than at rest"
    )


class GovernorConfig(_Strict):
    """The governor between the kinematic law and the exact linearization
    (nhmm.control.governor): the command λ(t)·ζr on the law's clock s, ṡ = λ.
    """

    enabled: StrictBool | None = Field(
        default=None,
        description="choose λ online within the margins; default: on for the mujoco plant "
        "with the exact linearization (not with the circle tracking law unless arm_alone; "
        "true there re-times the arm alone), off elsewhere",
    )
    arm_alone: StrictBool = Field(
        default=False,
        description="with the circle tracking platform: on by default for the mujoco plant "
        "too, re-timing the arm alone (the platform keeps the run's time)",
    )
    lambda_fixed: Annotated[StrictNum, Rng(1e-3, 1.0)] | None = Field(
        default=None, description="a constant λ instead (a fixed re-timing; any plant)"
    )
    torque_margin: Annotated[StrictNum, Rng(0.05, 1.0)] = Field(
        default=0.95, description="|τ_i| <= torque_margin × the motor's range"
    )
    friction_margin: Annotated[StrictNum, Rng(0.05, 1.0)] = Field(
        default=0.8, description="‖f_t‖ <= friction_margin × μ f_n at wheels and gears"
    )
    rate: Annotated[StrictNum, Rng(1e-3, 1e3)] = Field(
        default=2.0, description="largest growth rate of λ [1/s]"
    )
    brake: Annotated[StrictNum, Rng(1e-3, 1e3)] = Field(
        default=0.5,
        description="largest braking rate of λ planned ahead of a law's known jump [1/s]",
    )
    lambda_min: Annotated[StrictNum, Rng(1e-6, 1.0)] = Field(default=1e-4, description="smallest λ")
    lambda_start: Annotated[StrictNum, Rng(1e-6, 1.0)] = Field(
        default=1.0,
        description="largest λ(0): a law that decelerates hard from its start asks more of "
        "the contacts within milliseconds than its first step shows (docs/literature.md)",
    )

    @model_validator(mode="after")
    def _one_mode(self) -> GovernorConfig:
        if self.lambda_fixed is not None and self.enabled:
            raise ValueError("lambda_fixed is a fixed λ: it cannot be combined with enabled = true")
        return self


class RecordConfig(_Strict):
    """What a run records under its output folder."""

    mcap: StrictBool = Field(default=True, description="write run.mcap (Foxglove)")
    rrd: StrictBool = Field(default=True, description="write run.rrd (Rerun)")
    rate_hz: Annotated[StrictNum, Rng(1e-3, 1e4)] = Field(
        default=100.0, description="record rate [Hz]; 1/rate must be a whole multiple of log_dt"
    )


__all__ = [
    "DynamicsConfig",
    "GovernorConfig",
    "IntegrationConfig",
    "MujocoConfig",
    "PerturbationConfig",
    "RecordConfig",
    "RobotConfig",
    "ServoConfig",
]
