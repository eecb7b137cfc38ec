"""Plants: what turns the controllers' commands into motion.

Only the ``kinematic`` plant (ζ = ζr exactly) exists so far; ``ideal`` and
``mujoco`` come with the dynamics issues and share the interface of
:class:`nhmm.plants.base.Plant`.
"""

from nhmm.plants.base import Plant
from nhmm.plants.kinematic import KinematicPlant

PLANTS: dict[str, type[Plant]] = {"kinematic": KinematicPlant}

__all__ = ["PLANTS", "KinematicPlant", "Plant"]
