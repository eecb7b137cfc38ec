"""Scenario files: TOML, validated, SI units (degrees only where a key ends in ``_deg``).

A scenario names the robot's gear ratios, the parts it drives (``platform``,
``arm``, or both) with their start, target and kinematic controller, the
plant, the duration and the integration step. Every key is checked: an
unknown key, a wrong type or an out-of-range value raises
:class:`nhmm.errors.ScenarioError` naming the file, the key, the value and
what is allowed. See ``scenarios/README.md`` for the keys.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from nhmm.errors import ScenarioError

SCENARIO_VERSION = 1
PLANT_NAMES = ("kinematic", "ideal", "mujoco")

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class AstolfiConfig(_Strict):
    kind: Literal["astolfi"]
    k: PositiveFloat = Field(description="gain of u1 = -k x1 [1/s]")
    eigenvalues: list[FiniteFloat] | None = Field(
        default=None, description="spectrum of Λ; default all -2"
    )
    x1_deadband: Annotated[float, Field(ge=0)] | None = Field(
        default=None, description="|x1| at or below which u = 0; default from machine epsilon"
    )

    @model_validator(mode="after")
    def _negative(self) -> AstolfiConfig:
        if self.eigenvalues is not None and any(e >= 0 for e in self.eigenvalues):
            raise ValueError(f"eigenvalues {self.eigenvalues} must all be < 0")
        return self


class NCSPolynomialConfig(_Strict):
    kind: Literal["ncs_polynomial"]
    T: PositiveFloat = Field(description="horizon [s]")
    timing: Literal["constant", "smooth"] = Field(
        default="constant",
        description="the paper's constant w1 (ζr jumps to 0 at T), or the same path on a "
        "quintic clock (ζr starts and ends at 0)",
    )


class NCSIterativeConfig(_Strict):
    """Iterative NCS steering of the arm (nhmm.control.ncs_iterative)."""

    kind: Literal["ncs_iterative"]
    T: PositiveFloat = Field(description="horizon of each plan [s]")
    plans: int = Field(default=4, ge=1, description="largest number of plans")
    tolerance: float = Field(
        default=1e-6, ge=0.0, description="no new plan once max |θ − θ*| <= tolerance [rad]"
    )
    timing: Literal["constant", "smooth"] = Field(
        default="smooth", description="clock of the plans (see ncs_polynomial)"
    )


class ZhangHirschornConfig(_Strict):
    kind: Literal["zhang_hirschorn"]
    k1: PositiveFloat
    k2: PositiveFloat
    epsilon: PositiveFloat
    allow_gain_violation: bool = False


class CircleConfig(_Strict):
    kind: Literal["circle"]
    center: tuple[FiniteFloat, FiniteFloat]
    radius: PositiveFloat
    speed: PositiveFloat
    phase: FiniteFloat = 0.0
    clockwise: bool = False
    kx: PositiveFloat = 2.0
    ky: PositiveFloat = 4.0
    ktheta: PositiveFloat = 4.0


PlatformControllerConfig = Annotated[
    AstolfiConfig | NCSPolynomialConfig | ZhangHirschornConfig | CircleConfig,
    Field(discriminator="kind"),
]
ArmControllerConfig = Annotated[
    AstolfiConfig | NCSPolynomialConfig | NCSIterativeConfig, Field(discriminator="kind")
]


class PlatformConfig(_Strict):
    start: tuple[FiniteFloat, FiniteFloat, FiniteFloat] = Field(description="x [m], y [m], θ [rad]")
    target: tuple[FiniteFloat, FiniteFloat, FiniteFloat] = (0.0, 0.0, 0.0)
    controller: PlatformControllerConfig


def _check_joint_deg(values: tuple[float, float, float], name: str) -> None:
    for i, v in enumerate(values[:2]):
        if not (-90.0 < v < 90.0):
            raise ValueError(
                f"{name}[{i}] = {v} deg: theta{i + 1} must lie in the open interval (-90, 90) deg "
                "(the arm's chained-form chart)"
            )


class ArmConfig(_Strict):
    start_deg: tuple[FiniteFloat, FiniteFloat, FiniteFloat] = Field(description="θ1..θ3 [deg]")
    target_deg: tuple[FiniteFloat, FiniteFloat, FiniteFloat]
    phi_start: FiniteFloat = Field(default=0.0, description="φ(0) [rad]")
    phi_target: FiniteFloat = Field(description="φ at the target [rad]; must differ from phi_start")
    controller: ArmControllerConfig

    @model_validator(mode="after")
    def _in_chart(self) -> ArmConfig:
        _check_joint_deg(self.start_deg, "start_deg")
        _check_joint_deg(self.target_deg, "target_deg")
        if self.phi_target == self.phi_start:
            raise ValueError(
                f"phi_target = phi_start = {self.phi_start}: the first chained coordinate must "
                "move (Astolfi needs x1(0) != 0, NCS needs z1(0) != z1(T))"
            )
        return self

    @property
    def start_rad(self) -> tuple[float, float, float]:
        return tuple(math.radians(v) for v in self.start_deg)  # type: ignore[return-value]

    @property
    def target_rad(self) -> tuple[float, float, float]:
        return tuple(math.radians(v) for v in self.target_deg)  # type: ignore[return-value]


class RobotConfig(_Strict):
    a2: PositiveFloat = Field(description="gear ratio to joint 2 [-]")
    a3: PositiveFloat = Field(description="gear ratio to joint 3 [-]")


class IntegrationConfig(_Strict):
    dt: PositiveFloat = Field(description="integration / control step [s]")
    log_dt: PositiveFloat | None = Field(
        default=None, description="logging interval [s], a whole multiple of dt; default dt"
    )
    control_dt: PositiveFloat | None = Field(
        default=None,
        description="control step of the dynamic plants [s] (a whole multiple of their physics "
        "step); default dt. The kinematic plant always integrates with dt.",
    )


class ServoConfig(_Strict):
    """PI velocity servo of the mujoco plant: τ = kp e + ki ∫e, e the motor-rate error."""

    wheel_kp: PositiveFloat = Field(default=5.0, description="[N m s/rad]")
    wheel_ki: PositiveFloat = Field(default=50.0, description="[N m/rad]")
    joint1_kp: PositiveFloat = Field(default=2.0, description="[N m s/rad]")
    joint1_ki: PositiveFloat = Field(default=20.0, description="[N m/rad]")
    input_kp: PositiveFloat = Field(default=0.2, description="[N m s/rad]")
    input_ki: PositiveFloat = Field(default=2.0, description="[N m/rad]")


class MujocoConfig(_Strict):
    """Settings of the mujoco plant."""

    compensate_rolling: bool = Field(
        default=True, description="restore the J̇q̇ term MuJoCo omits in contact rows"
    )
    timestep: PositiveFloat | None = Field(
        default=None,
        le=0.001,
        description="physics step [s]; default the model's 0.5 ms. At most 1 ms: the contacts' "
        "and gear trains' solref time constant is 2 ms and MuJoCo needs two steps per time "
        "constant",
    )
    arm_feedback: Literal["joints", "gear_wheels"] = Field(
        default="joints",
        description="where the arm's controller reads θ2, θ3: at the joints, or at the gear "
        "sin-wheels before the (compliant) gear trains",
    )
    servo: ServoConfig = ServoConfig()


class DynamicsConfig(_Strict):
    """The torque-level controller of the dynamic plants (ideal, mujoco)."""

    controller: Literal["exact_linearization", "servo"] = Field(
        default="exact_linearization",
        description="exact linearization (paper §6), or the mujoco plant's PI velocity servo",
    )
    Km: PositiveFloat = Field(default=200.0, description="exact-linearization gain [1/s]")
    start_at_reference: bool = Field(
        default=True, description="start with ζ(0) = ζr(0) rather than at rest"
    )


class RecordConfig(_Strict):
    """What a run records under its output folder."""

    mcap: bool = Field(default=True, description="write run.mcap (Foxglove)")
    rrd: bool = Field(default=True, description="write run.rrd (Rerun)")
    rate_hz: PositiveFloat = Field(
        default=100.0, description="record rate [Hz]; 1/rate must be a whole multiple of log_dt"
    )


class Scenario(_Strict):
    version: Literal[1]
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1)]
    description: str = ""
    plant: Literal["kinematic", "ideal", "mujoco"] = "kinematic"
    duration: PositiveFloat = Field(description="simulated time [s]")
    robot: RobotConfig
    integration: IntegrationConfig
    platform: PlatformConfig | None = None
    arm: ArmConfig | None = None
    dynamics: DynamicsConfig = DynamicsConfig()
    mujoco: MujocoConfig = MujocoConfig()
    record: RecordConfig = RecordConfig()

    @model_validator(mode="after")
    def _parts(self) -> Scenario:
        if self.platform is None and self.arm is None:
            raise ValueError("a scenario needs at least one of [platform] and [arm]")
        return self


def _format_errors(source: str, err: ValidationError, data: dict[str, Any]) -> str:
    lines = [f"{source}: invalid scenario ({err.error_count()} problem(s)):"]
    for e in err.errors():
        key = ""
        for part in e["loc"]:
            if isinstance(part, int):
                key += f"[{part}]"
            elif part not in _KIND_TAGS:
                key += ("." if key else "") + part
        key = key or "(top level)"
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        if e["type"] == "literal_error" and "expected" in e.get("ctx", {}):
            msg = f"allowed: {e['ctx']['expected']}"
        value = e.get("input", None)
        shown = "(missing)" if e["type"] == "missing" else repr(value)
        lines.append(f"  key '{key}' = {shown}: {msg}")
    return "\n".join(lines)


_KIND_TAGS = {"astolfi", "ncs_polynomial", "zhang_hirschorn", "circle"}


def parse_scenario(data: dict[str, Any], source: str = "<scenario>") -> Scenario:
    """Validate a scenario given as a dict (already parsed TOML)."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(_format_errors(source, err, data)) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ScenarioError(f"{p}: no such scenario file") from None
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{p}: not valid TOML: {err}") from None
    return parse_scenario(data, str(p))
