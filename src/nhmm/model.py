"""The robot's MuJoCo model: the MJCF parts in ``models/``, composed and edited per scenario.

``models/unicycle`` (platform) and ``models/ncs_arm`` (arm) each simulate alone; the mobile
manipulator attaches the arm at the platform's ``attachment_site``. The arm's gear-train
equalities carry the ratios a2, a3 (polycoef slopes −a2, 1, −a3), set from the scenario.
The reference, :func:`compose_xml`, has dm_control's ``mjcf`` compose and edit the files into
MJCF text (about 70 ms); :func:`build_model` parses the nominal composition once per process
into a :class:`mujoco.MjSpec` and edits a copy by the same arithmetic (about 2 ms):
bit-identical models (``tests/test_model_cache.py``). ``RobotModel.xml``, the reference's
text, is written when first read (the recorders hash it).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from functools import cache, cached_property, partial
from pathlib import Path
from typing import Any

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
        """The parts of a robot with the platform, the arm, or both."""
        if not (platform or arm):
            raise NhmmError("a model needs the platform, the arm, or both")
        return cls.BOTH if platform and arm else cls.PLATFORM if platform else cls.ARM


ARM_PREFIX = "ncs_arm/"


def models_dir() -> Path:
    """Where the MJCF files live: in the wheel, or in the source tree."""
    return package_data("models", "unicycle/unicycle.xml")


@dataclass(frozen=True)
class RobotModel:
    """A compiled model and the name prefix of each part in it.

    ``text`` writes the MJCF the model compiles from (:func:`compose_xml`), called once,
    when :attr:`xml` is first read.
    """

    model: mujoco.MjModel
    parts: Parts
    arm_prefix: str
    text: Callable[[], str] = field(repr=False, compare=False)

    @cached_property
    def xml(self) -> str:
        """The composed MJCF text that compiles to :attr:`model` (bit for bit)."""
        return self.text()

    @property
    def has_platform(self) -> bool:
        """Whether the model holds the platform."""
        return self.parts in (Parts.PLATFORM, Parts.BOTH)

    @property
    def has_arm(self) -> bool:
        """Whether the model holds the arm."""
        return self.parts in (Parts.ARM, Parts.BOTH)


@dataclass(frozen=True)
class ModelScales:
    """The simulated robot off the MJCF's nominal values (``[perturbation]``); 1 = nominal.

    ``train_stiffness`` scales the gear trains' stiffness (:func:`_set_trains`); ``link_mass``
    the arm links' and ``chassis_mass`` the chassis' mass and inertia together (the same shape,
    density scaled), ``inertia`` their inertia once more (a different shape: mass further out
    or in); ``floor_friction`` and ``gear_friction`` set the sliding μ of the wheel–floor and
    ball–wheel contacts (None: the MJCF's 1.0); ``torque_limit`` scales every motor's range;
    ``wheel_radius`` the drive wheels' radius (collision and visual), with the casters moved so
    that they still touch the floor when the wheels do and the chassis' rest height following
    (it is settled anyway).
    """

    train_stiffness: float = 1.0
    link_mass: float = 1.0
    chassis_mass: float = 1.0
    inertia: float = 1.0
    floor_friction: float | None = None
    gear_friction: float | None = None
    torque_limit: float = 1.0
    wheel_radius: float = 1.0


LINKS = ("link1", "link2", "link3")
"""The arm's link bodies (``link_mass``)."""


def _scale_inertial(root: Any, body: str, mass: float, inertia: float) -> None:
    inertial = root.find("body", body).inertial
    inertial.mass = inertial.mass * mass
    inertial.diaginertia = [v * mass * inertia for v in inertial.diaginertia]


def _friction(el: Any, tag: str) -> list[float]:
    """An element's friction: its own, else its default class's (the models set one)."""
    own = el.friction if el.friction is not None else getattr(el.dclass, tag).friction
    return [float(v) for v in own]


def _scale_wheels(root: Any, s: float) -> None:
    """Drive wheels' radius × s; casters (spheres) lowered or raised to the wheels' bottom."""
    r_old = float(root.find("geom", "left_wheel").dclass.geom.size[0])
    r_new = r_old * s
    for side in ("left_wheel", "right_wheel"):
        for geom in root.find("body", side).find_all("geom"):
            size = [
                float(v) for v in (geom.size if geom.size is not None else geom.dclass.geom.size)
            ]
            geom.size = [r_new, *size[1:]] if geom.type == "cylinder" else [r_new, r_new, *size[2:]]
    for name in ("front_caster", "rear_caster"):
        caster = root.find("geom", name)
        r_c = float(caster.dclass.geom.size[0])
        caster.pos = [caster.pos[0], caster.pos[1], r_c - r_new]
    chassis = root.find("body", "chassis")
    chassis.pos = [chassis.pos[0], chassis.pos[1], r_new]


def _apply_scales(root: Any, parts: Parts, prefix: str, sc: ModelScales) -> None:
    """Edit the composed MJCF in place (before compiling) by ``sc``."""
    if parts is not Parts.PLATFORM:
        if sc.link_mass != 1.0 or sc.inertia != 1.0:
            for link in LINKS:
                _scale_inertial(root, prefix + link, sc.link_mass, sc.inertia)
        if sc.gear_friction is not None:
            for pair in root.find_all("contact"):
                if pair.tag == "pair":
                    mu = _friction(pair, "pair")
                    pair.friction = [sc.gear_friction, sc.gear_friction, *mu[2:]]
    if parts is not Parts.ARM:
        if sc.chassis_mass != 1.0 or sc.inertia != 1.0:
            _scale_inertial(root, "chassis", sc.chassis_mass, sc.inertia)
        if sc.wheel_radius != 1.0:
            _scale_wheels(root, sc.wheel_radius)
        if sc.floor_friction is not None:  # MuJoCo takes the larger μ of the two geoms
            for name in ("floor", "left_wheel", "right_wheel"):
                geom = root.find("geom", name)
                geom.friction = [sc.floor_friction, *_friction(geom, "geom")[1:]]
    if sc.torque_limit != 1.0:
        for act in root.find_all("actuator"):
            act.ctrlrange = [float(v) * sc.torque_limit for v in act.ctrlrange]


def _slopes(ratios: GearRatios) -> dict[str, float]:
    """The gear trains' polycoef slopes by equality name (without the arm's prefix)."""
    return {"joint2_train": -ratios.a2, "gear2_input_train": 1.0, "joint3_train": -ratios.a3}


def _set_trains(arm: object, ratios: GearRatios, stiffness: float) -> None:
    """The trains' ratios (polycoef slopes) and stiffness: MuJoCo's reference acceleration of a
    soft constraint is −b v − k r with k = 1/(d_max² τ² ζ²), b = 2/(d_max τ) (solref = (τ, ζ)),
    so τ / sqrt(s) with ζ kept scales k by s (and b by sqrt(s): the damping ratio stays).
    """
    for name, slope in _slopes(ratios).items():
        eq = arm.find("equality", name)  # type: ignore[attr-defined]
        eq.polycoef = [0.0, slope, 0.0, 0.0, 0.0]
        if stiffness != 1.0:
            tau, zeta = eq.solref
            eq.solref = [tau / stiffness**0.5, zeta]


def _compose(parts: Parts, ratios: GearRatios, sc: ModelScales) -> Any:
    """The dm_control MJCF root of the given parts, edited."""
    os.environ.setdefault("MUJOCO_GL", "disable")
    from dm_control import mjcf

    root_dir = models_dir()
    if parts is Parts.PLATFORM:
        root = mjcf.from_path(str(root_dir / "unicycle" / "scene.xml"))
    elif parts is Parts.ARM:
        root = mjcf.from_path(str(root_dir / "ncs_arm" / "scene.xml"))
        _set_trains(root, ratios, sc.train_stiffness)
    else:
        root = mjcf.from_path(str(root_dir / "unicycle" / "scene.xml"))
        arm = mjcf.from_path(str(root_dir / "ncs_arm" / "ncs_arm.xml"))
        _set_trains(arm, ratios, sc.train_stiffness)
        root.find("site", "attachment_site").attach(arm)
        root.model = "mobile_manipulator"
    _apply_scales(root, parts, ARM_PREFIX if parts is Parts.BOTH else "", sc)
    return root


def compose_xml(parts: Parts, ratios: GearRatios, scales: ModelScales | None = None) -> str:
    """The reference: dm_control's MJCF text of ``parts`` at ``ratios``, ``scales`` applied."""
    root = _compose(parts, ratios, scales or ModelScales())
    if root.get_assets():
        raise NhmmError(f"{models_dir()}: the models carry asset files; text cannot hold them")
    return str(root.to_xml_string())


NOMINAL = GearRatios(1.0, 1.0)
_SPEC_LOCK = threading.Lock()


@cache
def _nominal_spec(parts: Parts) -> mujoco.MjSpec:
    """The nominal composition of ``parts``, parsed once per process (never edited: copied)."""
    return mujoco.MjSpec.from_string(compose_xml(parts, NOMINAL))


def _edit_spec(
    spec: mujoco.MjSpec, parts: Parts, prefix: str, r: GearRatios, sc: ModelScales
) -> None:
    """:func:`_set_trains` and :func:`_apply_scales` on a spec: the same values by the same
    arithmetic (the spec holds every attribute resolved, its default class's included).
    """
    if parts is not Parts.PLATFORM:
        for name, slope in _slopes(r).items():
            eq = spec.equality(prefix + name)
            eq.data = [0.0, slope, 0.0, 0.0, 0.0, *eq.data[5:]]  # polycoef, then the rest
            if sc.train_stiffness != 1.0:
                tau, zeta = (float(v) for v in eq.solref)
                eq.solref = [tau / sc.train_stiffness**0.5, zeta]
        if sc.link_mass != 1.0 or sc.inertia != 1.0:
            for link in LINKS:
                _scale_body(spec.body(prefix + link), sc.link_mass, sc.inertia)
        if sc.gear_friction is not None:
            for pair in spec.pairs:
                pair.friction = [sc.gear_friction, sc.gear_friction, *pair.friction[2:]]
    if parts is not Parts.ARM:
        if sc.chassis_mass != 1.0 or sc.inertia != 1.0:
            _scale_body(spec.body("chassis"), sc.chassis_mass, sc.inertia)
        if sc.wheel_radius != 1.0:
            _spec_wheels(spec, sc.wheel_radius)
        if sc.floor_friction is not None:
            for name in ("floor", "left_wheel", "right_wheel"):
                geom = spec.geom(name)
                geom.friction = [sc.floor_friction, *geom.friction[1:]]
    if sc.torque_limit != 1.0:
        for act in spec.actuators:
            act.ctrlrange = [float(v) * sc.torque_limit for v in act.ctrlrange]


def _scale_body(body: Any, mass: float, inertia: float) -> None:
    """:func:`_scale_inertial` on a spec's body."""
    body.mass = body.mass * mass
    body.inertia = [float(v) * mass * inertia for v in body.inertia]


def _spec_wheels(spec: mujoco.MjSpec, s: float) -> None:
    """:func:`_scale_wheels` on a spec (the wheels' geoms are sized by their classes)."""
    r_new = float(spec.geom("left_wheel").size[0]) * s
    for side in ("left_wheel", "right_wheel"):
        for geom in spec.body(side).geoms:
            size = [float(v) for v in geom.size]
            cylinder = geom.type == mujoco.mjtGeom.mjGEOM_CYLINDER
            geom.size = [r_new, *size[1:]] if cylinder else [r_new, r_new, size[2]]
    for name in ("front_caster", "rear_caster"):
        caster = spec.geom(name)
        caster.pos = [caster.pos[0], caster.pos[1], float(caster.size[0]) - r_new]
    chassis = spec.body("chassis")
    chassis.pos = [chassis.pos[0], chassis.pos[1], r_new]


def build_model(
    parts: Parts, ratios: GearRatios, scales: ModelScales | None = None, *, cached: bool = True
) -> RobotModel:
    """Compose and compile the model of the given parts with gear ratios a2, a3, off the
    MJCF's nominal values by ``scales`` (None: nominal).

    Args:
        parts: Which parts the model holds.
        ratios: The gear trains' ratios a2, a3.
        scales: The model off its nominal values; None: nominal.
        cached: Edit a copy of the nominal spec parsed once per process; False: compile
            the reference text (:func:`compose_xml`). The same model either way.
    """
    sc = scales or ModelScales()
    prefix = ARM_PREFIX if parts is Parts.BOTH else ""
    text = partial(compose_xml, parts, ratios, sc)
    if not cached:
        model = mujoco.MjModel.from_xml_string(text())
    else:
        with _SPEC_LOCK:
            spec = _nominal_spec(parts).copy()
        _edit_spec(spec, parts, prefix, ratios, sc)
        model = spec.compile()
    return RobotModel(model=model, parts=parts, arm_prefix=prefix, text=text)
