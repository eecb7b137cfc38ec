"""Scenario files: TOML, validated, SI units (degrees only where a key ends in ``_deg``).

A scenario names the robot's gear ratios, the parts it drives (``platform``,
``arm``, or both) with their start, target and kinematic controller, the
plant, the duration and the integration step. Every key is checked: an
unknown key, a wrong type or an out-of-range value raises
:class:`nhmm.errors.ScenarioError` naming the file, the key, the value and
what is allowed (and, for an unknown key, the nearest allowed one). See
``scenarios/README.md`` for the keys.

The parts' ``controller`` tables are a law's config, chosen by ``kind`` among the
registered laws (:mod:`nhmm.control.registry`): each law's keys live next to the law.
The other sections are in :mod:`nhmm.scenario_sections`; reading files and wording
errors in :mod:`nhmm.file_input`.
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Annotated, Any, TypeAlias

from pydantic import (
    Field,
    PlainValidator,
    SerializeAsAny,
    Strict,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from nhmm.config_types import ANGLE_RAD, GAIN, POSITION_M, LawConfig, Rng, StrictNum
from nhmm.config_types import StrictModel as _Strict
from nhmm.control.registry import UnknownLaw, lookup
from nhmm.errors import ScenarioError
from nhmm.file_input import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    KeyedError,
    NestedErrors,
    depth,
    format_errors,
    read_toml,
)
from nhmm.plants import PlantName
from nhmm.scenario_sections import (
    DynamicsConfig,
    GovernorConfig,
    IntegrationConfig,
    MujocoConfig,
    PerturbationConfig,
    RecordConfig,
    RobotConfig,
    ServoConfig,
)
from nhmm.windows import WindowConfig


def _law_config(part: str) -> Any:
    """The validator of ``[<part>.controller]``: the registered law's config by ``kind``."""

    def validate(value: Any) -> LawConfig:
        if isinstance(value, LawConfig):
            value = value.model_dump()
        if not isinstance(value, dict):
            raise ValueError(f"a table with the law's kind and keys, got {value!r}")
        kind = value.get("kind")
        if kind is None:
            near = difflib.get_close_matches("kind", [str(k) for k in value], n=1, cutoff=0.6)
            hint = f" (is '{near[0]}' meant to be 'kind'?)" if near else ""
            raise KeyedError("kind", None, f"missing: every controller table names its law{hint}")
        try:
            entry = lookup(kind, part)
        except UnknownLaw as err:
            raise KeyedError("kind", kind, str(err)) from None
        try:
            return entry.config.model_validate(value)
        except ValidationError as err:
            raise NestedErrors(entry.config, err, f"law {kind!r}") from None

    return PlainValidator(validate)


PlatformLaw: TypeAlias = Annotated[SerializeAsAny[LawConfig], _law_config("platform")]
"""``[platform.controller]``: a registered platform law's config (``nhmm list --laws``)."""
ArmLaw: TypeAlias = Annotated[SerializeAsAny[LawConfig], _law_config("arm")]
"""``[arm.controller]``: a registered arm law's config."""


class PlatformConfig(_Strict):
    """The ``[platform]`` table: the platform's start, target and controller."""

    start: tuple[POSITION_M, POSITION_M, ANGLE_RAD] = Field(description="x [m], y [m], θ [rad]")
    target: tuple[POSITION_M, POSITION_M, ANGLE_RAD] = (0.0, 0.0, 0.0)
    controller: PlatformLaw


MIN_PHI_MOVE = 1e-6
"""Least |phi_target − phi_start| [rad]: an NCS plan's conditioning goes like (Δφ)³."""

JOINT_DEG: TypeAlias = Annotated[StrictNum, Rng(-3600.0, 3600.0)]
"""Joint angles [deg]; θ1, θ2 must further lie in the chart, (−90, 90)."""


def _check_joint_deg(values: tuple[float, float, float], name: str) -> None:
    for i, v in enumerate(values[:2]):
        if not (-90.0 < v < 90.0):
            raise ValueError(
                f"{name}[{i}] = {v} deg: theta{i + 1} must lie in the open interval (-90, 90) deg "
                "(the arm's chained-form chart)"
            )


class ArmConfig(_Strict):
    """The ``[arm]`` table: the arm's start, target (in degrees) and controller."""

    start_deg: tuple[JOINT_DEG, JOINT_DEG, JOINT_DEG] = Field(description="θ1..θ3 [deg]")
    target_deg: tuple[JOINT_DEG, JOINT_DEG, JOINT_DEG]
    phi_start: ANGLE_RAD = Field(default=0.0, description="φ(0) [rad]")
    phi_target: ANGLE_RAD = Field(description="φ at the target [rad]; must differ from phi_start")
    controller: ArmLaw

    @model_validator(mode="after")
    def _in_chart(self) -> ArmConfig:
        _check_joint_deg(self.start_deg, "start_deg")
        _check_joint_deg(self.target_deg, "target_deg")
        return self

    @field_validator("phi_target")
    @classmethod
    def _phi_moves(cls, v: float, info: ValidationInfo) -> float:
        start = info.data.get("phi_start", 0.0)
        if not abs(v - start) >= MIN_PHI_MOVE:
            raise ValueError(
                f"phi_target - phi_start = {v - start:g} rad (phi_start = {start:g}): must be "
                f"at least {MIN_PHI_MOVE:g} rad in magnitude; the first chained coordinate must "
                "move (Astolfi needs x1(0) != 0, NCS needs z1(0) != z1(T))"
            )
        return v

    @property
    def start_rad(self) -> tuple[float, float, float]:
        """The start's joint angles θ1..θ3 [rad]."""
        return tuple(math.radians(v) for v in self.start_deg)  # type: ignore[return-value]

    @property
    def target_rad(self) -> tuple[float, float, float]:
        """The target's joint angles θ1..θ3 [rad]."""
        return tuple(math.radians(v) for v in self.target_deg)  # type: ignore[return-value]


class Scenario(_Strict):
    """A validated scenario file: which robot, where it starts and goes, how it is run."""

    version: Annotated[int, Strict(), Field(ge=1, le=1, description="file format version: 1")]
    name: Annotated[
        str, Strict(), Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1, max_length=100)
    ]
    description: Annotated[str, Strict(), Field(max_length=1000)] = ""
    plant: PlantName = "kinematic"
    duration: Annotated[StrictNum, Rng(1e-3, 1e5)] = Field(description="simulated time [s]")
    robot: RobotConfig
    integration: IntegrationConfig
    platform: PlatformConfig | None = None
    arm: ArmConfig | None = None
    dynamics: DynamicsConfig = DynamicsConfig()
    mujoco: MujocoConfig = MujocoConfig()
    perturbation: PerturbationConfig = PerturbationConfig()
    governor: GovernorConfig = GovernorConfig()
    record: RecordConfig = RecordConfig()
    window: WindowConfig = WindowConfig()

    @model_validator(mode="after")
    def _parts(self) -> Scenario:
        if self.platform is None and self.arm is None:
            raise ValueError("a scenario needs at least one of [platform] and [arm]")
        return self

    def with_overrides(self, overrides: dict[str, Any], source: str | None = None) -> Scenario:
        """A copy with dotted keys replaced, validated like a file (same messages).

        Example: ``sc.with_overrides({"arm.controller.k": 2.0, "duration": 5})``. A key
        whose table the scenario lacks creates it (``{"mujoco.timestep": 0.001}``); a
        whole table may be given as a dict. Raises :class:`ScenarioError` naming the key.

        Args:
            overrides: Dotted key -> value (TOML types: numbers, strings, bools, lists).
            source: What to call the result in errors; default ``<name> with overrides``.
        """
        data = self.model_dump(mode="python", exclude_none=True)
        for key, value in overrides.items():
            parts = key.split(".")
            if not all(parts):
                raise ScenarioError(f"override key {key!r}: empty part in a dotted key")
            node = data
            for part in parts[:-1]:
                child = node.get(part)
                if child is None:
                    child = node[part] = {}
                if not isinstance(child, dict):
                    raise ScenarioError(f"override key {key!r}: '{part}' is a value, not a table")
                node = child
            node[parts[-1]] = _plain(value)
        return parse_scenario(data, source or f"scenario '{self.name}' with overrides")


def _plain(value: Any) -> Any:
    """Tuples as lists (what a TOML file gives), recursively."""
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def parse_scenario(data: dict[str, Any], source: str = "<scenario>") -> Scenario:
    """Validate a scenario given as a dict (already parsed TOML)."""
    d = depth(data)
    if d > MAX_DEPTH:
        raise ScenarioError(
            f"{source}: nested {d} levels deep; a scenario is at most {MAX_DEPTH} "
            "(tables and arrays)"
        )
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_errors(source, err, Scenario)) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file."""
    return parse_scenario(read_toml(path), str(Path(path)))


__all__ = [
    "ANGLE_RAD",
    "GAIN",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "POSITION_M",
    "ArmConfig",
    "DynamicsConfig",
    "GovernorConfig",
    "IntegrationConfig",
    "MujocoConfig",
    "PerturbationConfig",
    "PlatformConfig",
    "RecordConfig",
    "Rng",
    "RobotConfig",
    "Scenario",
    "ServoConfig",
    "StrictNum",
    "load_scenario",
    "parse_scenario",
    "read_toml",
]
