"""The robot's MuJoCo model: the MJCF parts in ``models/`` composed with dm_control's ``mjcf``.

``models/unicycle`` (platform) and ``models/ncs_arm`` (arm) each simulate
alone; the mobile manipulator attaches the arm at the platform's
``attachment_site``. The gear-train equalities of the arm carry the ratios
a2, a3 (polycoef slopes −a2, 1, −a3), set here from the scenario.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import mujoco

from nhmm.bundled import package_data
from nhmm.errors import NhmmError
from nhmm.kinematics.ncs_arm import GearRatios


class Parts(Enum):
    """Which parts of the robot a model holds."""

    PLATFORM = "platform"
    ARM = "arm"
    BOTH = "both"

    @classmethod
    def of(cls, platform: bool, arm: bool) -> Parts:
        if platform and arm:
            return cls.BOTH
        if platform:
            return cls.PLATFORM
        if arm:
            return cls.ARM
        raise NhmmError("a model needs the platform, the arm, or both")


ARM_PREFIX = "ncs_arm/"


def models_dir() -> Path:
    """Where the MJCF files live: in the wheel, or in the source tree."""
    return package_data("models", "unicycle/unicycle.xml")


@dataclass(frozen=True)
class RobotModel:
    """A compiled model and the name prefix of each part in it."""

    model: mujoco.MjModel
    parts: Parts
    arm_prefix: str
    xml: str

    @property
    def has_platform(self) -> bool:
        return self.parts in (Parts.PLATFORM, Parts.BOTH)

    @property
    def has_arm(self) -> bool:
        return self.parts in (Parts.ARM, Parts.BOTH)


def _set_trains(arm: object, ratios: GearRatios, stiffness: float) -> None:
    """The trains' ratios (polycoef slopes) and stiffness: MuJoCo's reference acceleration of a
    soft constraint is −b v − k r with k = 1/(d_max² τ² ζ²), b = 2/(d_max τ) (solref = (τ, ζ)),
    so τ / sqrt(s) with ζ kept scales k by s (and b by sqrt(s): the damping ratio stays)."""
    slopes = {"joint2_train": -ratios.a2, "gear2_input_train": 1.0, "joint3_train": -ratios.a3}
    for name, slope in slopes.items():
        eq = arm.find("equality", name)  # type: ignore[attr-defined]
        eq.polycoef = [0.0, slope, 0.0, 0.0, 0.0]
        if stiffness != 1.0:
            tau, zeta = eq.solref
            eq.solref = [tau / stiffness**0.5, zeta]


def build_model(parts: Parts, ratios: GearRatios, train_stiffness: float = 1.0) -> RobotModel:
    """Compose and compile the model of the given parts with gear ratios a2, a3 and the gear
    trains' stiffness scaled by ``train_stiffness`` (1: the MJCF's)."""
    os.environ.setdefault("MUJOCO_GL", "disable")
    from dm_control import mjcf

    root_dir = models_dir()
    if parts is Parts.PLATFORM:
        root = mjcf.from_path(str(root_dir / "unicycle" / "scene.xml"))
        prefix = ""
    elif parts is Parts.ARM:
        root = mjcf.from_path(str(root_dir / "ncs_arm" / "scene.xml"))
        _set_trains(root, ratios, train_stiffness)
        prefix = ""
    else:
        root = mjcf.from_path(str(root_dir / "unicycle" / "scene.xml"))
        arm = mjcf.from_path(str(root_dir / "ncs_arm" / "ncs_arm.xml"))
        _set_trains(arm, ratios, train_stiffness)
        root.find("site", "attachment_site").attach(arm)
        root.model = "mobile_manipulator"
        prefix = ARM_PREFIX
    xml = root.to_xml_string()
    model = mujoco.MjModel.from_xml_string(xml, assets=root.get_assets())
    return RobotModel(model=model, parts=parts, arm_prefix=prefix, xml=xml)
