"""The interface every plant shares."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from nhmm.control.base import RobotController


class Plant(ABC):
    """A plant advances the robot's state (t, q, ζ) under a kinematic controller.

    Kinematic controllers give ζr; how the plant realizes ζr (exactly, or
    through dynamics and a torque-level controller) is the plant's business.
    """

    name: str = "plant"
    zeta_is_reference: bool = False
    """True for plants that realize ζ = ζr exactly (the kinematic plant)."""

    @abstractmethod
    def reset(self, q0: np.ndarray, zeta0: np.ndarray | None = None) -> None:
        """Start at configuration q0 (shape (8,)) with ζ = zeta0 (default 0) at t = 0."""

    @abstractmethod
    def step(self, controller: RobotController, dt: float) -> None:
        """Advance by dt [s]."""

    @property
    @abstractmethod
    def t(self) -> float:
        """Simulation time [s]."""

    @property
    @abstractmethod
    def q(self) -> np.ndarray:
        """Configuration, shape (8,)."""

    @property
    def q_feedback(self) -> np.ndarray:
        """The configuration the kinematic controller is given (its sensors); default q."""
        return self.q

    @property
    @abstractmethod
    def zeta(self) -> np.ndarray:
        """Auxiliary velocities ζ, shape (4,), as realized over the last step."""
