"""Plants: what turns the controllers' commands into motion.

- ``kinematic``: ζ = ζr exactly (the paper's "hypothetical" curves);
- ``mujoco``: full MuJoCo physics, rolling enforced by contacts, motors
  driven by a PI velocity servo until the dynamic controller lands.

``ideal`` comes with the dynamic-controller issue. All share
:class:`nhmm.plants.base.Plant`; :func:`make_plant` builds one for a scenario.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from nhmm.errors import ScenarioError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.plants.base import Plant
from nhmm.plants.kinematic import KinematicPlant

if TYPE_CHECKING:
    from nhmm.scenario import Scenario


def _kinematic(sc: Scenario) -> Plant:
    return KinematicPlant(GearRatios(sc.robot.a2, sc.robot.a3))


def _mujoco(sc: Scenario) -> Plant:
    from nhmm.model import Parts
    from nhmm.plants.mujoco_plant import MujocoPlant, ServoGains

    cfg = sc.mujoco
    return MujocoPlant(
        GearRatios(sc.robot.a2, sc.robot.a3),
        Parts.of(sc.platform is not None, sc.arm is not None),
        servo=ServoGains(**cfg.servo.model_dump()),
        compensate=cfg.compensate_rolling,
    )


PLANTS: dict[str, Callable[[Scenario], Plant]] = {"kinematic": _kinematic, "mujoco": _mujoco}


def make_plant(name: str, sc: Scenario) -> Plant:
    """The plant ``name`` for scenario ``sc``."""
    if name not in PLANTS:
        raise ScenarioError(f"plant {name!r}: allowed are {sorted(PLANTS)}")
    return PLANTS[name](sc)


__all__ = ["PLANTS", "KinematicPlant", "Plant", "make_plant"]
