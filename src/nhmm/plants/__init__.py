"""Plants: what turns the controllers' commands into motion.

- ``kinematic``: ζ = ζr exactly (the paper's "hypothetical" curves);
- ``ideal``: the reduced dynamics (7) with exact constraints, M and bias
  from the same MJCF, driven by exact linearization;
- ``mujoco``: full MuJoCo physics, rolling enforced by contacts, driven by
  exact linearization (or a PI velocity servo, ``[dynamics] controller``).

All share
:class:`nhmm.plants.base.Plant`; :func:`make_plant` builds one for a scenario.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Literal, get_args

from nhmm.errors import ScenarioError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.plants.base import Plant
from nhmm.plants.kinematic import KinematicPlant

if TYPE_CHECKING:
    from nhmm.model import ModelScales
    from nhmm.scenario import Scenario


def plant_ratios(sc: Scenario) -> GearRatios:
    """The gear ratios of the simulated trains: ``[perturbation]``'s, else ``[robot]``'s."""
    p = sc.perturbation
    return GearRatios(sc.robot.a2 if p.a2 is None else p.a2, sc.robot.a3 if p.a3 is None else p.a3)


_MASSES = frozenset({"link_mass", "chassis_mass", "inertia", "wheel_radius"})
"""What the ideal plant takes of the model (its M, bias and G come from the MJCF)."""
APPLIES: dict[str, frozenset[str]] = {
    "kinematic": frozenset({"a2", "a3"}),
    "ideal": frozenset({"a2", "a3"}) | _MASSES,
    "mujoco": frozenset({"a2", "a3", "train_stiffness", "floor_friction", "gear_friction"})
    | _MASSES
    | {"torque_limit", "encoder_noise", "encoder_step", "noise_seed", "control_delay"},
}
"""Which ``[perturbation]`` keys each plant applies (mujoco: all of them)."""


def applied_perturbation(sc: Scenario, plant: str) -> dict[str, object] | None:
    """What of ``[perturbation]`` the plant applies (for summary.json); None when nominal."""
    p = sc.perturbation
    if p.is_nominal:
        return None
    r = plant_ratios(sc)
    out: dict[str, object] = {**p.model_dump(exclude_none=True), "a2": r.a2, "a3": r.a3}
    given = p.model_dump(exclude_defaults=True)
    skipped = sorted(k for k in given if k not in APPLIES[plant])
    if skipped:
        out["not_applied"] = skipped
    return out


def model_scales(sc: Scenario) -> ModelScales:
    """The MJCF edits ``[perturbation]`` asks of the dynamic plants' model."""
    from nhmm.model import ModelScales

    p = sc.perturbation
    return ModelScales(
        train_stiffness=p.train_stiffness,
        link_mass=p.link_mass,
        chassis_mass=p.chassis_mass,
        inertia=p.inertia,
        floor_friction=p.floor_friction,
        gear_friction=p.gear_friction,
        torque_limit=p.torque_limit,
        wheel_radius=p.wheel_radius,
    )


def _kinematic(sc: Scenario) -> Plant:
    return KinematicPlant(plant_ratios(sc))


def _mujoco(sc: Scenario) -> Plant:
    from nhmm.control.dynamic import ExactLinearization
    from nhmm.model import Parts
    from nhmm.plants.mujoco.governor.traction import Margins
    from nhmm.plants.mujoco.plant import MujocoPlant
    from nhmm.plants.mujoco.sensing import Sensing
    from nhmm.plants.mujoco.settings import ServoGains

    cfg = sc.mujoco
    dyn = sc.dynamics
    return MujocoPlant(
        plant_ratios(sc),
        Parts.of(sc.platform is not None, sc.arm is not None),
        servo=ServoGains(**cfg.servo.model_dump()),
        compensate=cfg.compensate_rolling,
        dynamic=ExactLinearization(dyn.Km) if dyn.controller == "exact_linearization" else None,
        arm_feedback=cfg.arm_feedback,
        timestep=cfg.timestep,
        scales=model_scales(sc),
        sensing=Sensing(
            sc.perturbation.encoder_noise,
            sc.perturbation.encoder_step,
            sc.perturbation.control_delay,
            sc.perturbation.noise_seed,
        ),
        margins=Margins(sc.governor.torque_margin, sc.governor.friction_margin),
    )


def _ideal(sc: Scenario) -> Plant:
    from nhmm.control.dynamic import ExactLinearization
    from nhmm.model import Parts
    from nhmm.plants.ideal import IdealPlant

    if sc.dynamics.controller != "exact_linearization":
        raise ScenarioError(
            f"scenario '{sc.name}': key 'dynamics.controller' = {sc.dynamics.controller!r}: "
            "the ideal plant is driven by 'exact_linearization' only"
        )
    return IdealPlant(
        plant_ratios(sc),
        Parts.of(sc.platform is not None, sc.arm is not None),
        ExactLinearization(sc.dynamics.Km),
        model_scales(sc),  # its reduced dynamics use M, bias and G only (APPLIES says which)
    )


PlantName = Literal["kinematic", "ideal", "mujoco"]
"""The plants a scenario's ``plant`` key and ``--plant`` take."""
PLANTS: dict[str, Callable[[Scenario], Plant]] = dict(
    zip(get_args(PlantName), (_kinematic, _ideal, _mujoco), strict=True)
)
"""Each plant's factory, by :data:`PlantName`."""


def make_plant(name: str, sc: Scenario) -> Plant:
    """The plant ``name`` for scenario ``sc``."""
    if name not in PLANTS:
        raise ScenarioError(f"plant {name!r}: allowed are {sorted(PLANTS)}")
    return PLANTS[name](sc)


__all__ = [
    "APPLIES",
    "PLANTS",
    "KinematicPlant",
    "Plant",
    "PlantName",
    "applied_perturbation",
    "make_plant",
    "model_scales",
    "plant_ratios",
]


def posing_plant(sc: Scenario) -> Plant:
    """A nominal mujoco plant of the scenario's parts, only to pose bodies from given q
    (``.pose(q)``, ``.robot``): what the recorders draw a kinematic run with.
    """
    from nhmm.model import Parts
    from nhmm.plants.mujoco.plant import MujocoPlant

    return MujocoPlant(plant_ratios(sc), Parts.of(sc.platform is not None, sc.arm is not None))
