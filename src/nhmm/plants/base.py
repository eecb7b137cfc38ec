"""The interface every plant shares."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Protocol

import numpy as np

from nhmm.control.base import RobotController
from nhmm.errors import NhmmError

if TYPE_CHECKING:
    import mujoco

    from nhmm.control.governor import GovernedController
    from nhmm.model import RobotModel


class RunLog(Protocol):
    """Where a run's logged instants go (:class:`nhmm.run_log.RunLogger`), as
    :meth:`Plant.run_steps` fills it.

    The arrays hold one row per logged instant: ``t`` (rows,) [s], ``q`` (rows, 8),
    ``zeta``, ``zeta_ref``, ``zeta_ref_dot`` (rows, 4), ``torque`` (rows, motors) [N m].
    """

    every: int
    """Control steps between logged instants."""
    k: int
    """The control step the run is at: the last one done, or the one that failed."""
    rows: int
    """Rows logged so far."""
    record_every: int
    """Every ``record_every``-th row a plant that writes the rows itself also keeps the
    qpos and slip sample of, for :meth:`written` (0: none)."""
    t: np.ndarray
    q: np.ndarray
    zeta: np.ndarray
    zeta_ref: np.ndarray
    zeta_ref_dot: np.ndarray
    torque: np.ndarray

    def instant(self) -> None:
        """Log the plant's current instant as row :attr:`rows` and check it (raises to stop
        the run).
        """

    def check(self, row: int) -> None:
        """The state check of logged row ``row`` (raises :class:`NhmmError` if bad)."""

    def written(self, rows: int, recorded: tuple[np.ndarray, np.ndarray] | None) -> None:
        """The plant wrote the rows before ``rows`` itself (``recorded``: the qpos and slip
        sample of every :attr:`record_every`-th row, or None).
        """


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

    # ----- optional capabilities: defaults for a plant that lacks them ----------------------
    def why_not_native(self, controller: RobotController) -> str | None:
        """Why :meth:`run_steps` cannot run ``controller`` in one compiled call per stretch
        (a sentence), or None when it can. Default: no plant but the mujoco and kinematic
        plants can.
        """
        return f"the {self.name} plant has no native path"

    def run_steps(self, controller: RobotController, dt: float, n: int, log: RunLog) -> None:
        """Advance ``n`` control steps of ``dt`` [s], logging every ``log.every``-th (and,
        on a run's first call, its start) into ``log``; ``log.k`` counts the steps.

        Default: the Python loop, :meth:`RobotController.at_step` where a part re-plans,
        :meth:`step`, and :meth:`RunLog.instant` at each logged instant. The mujoco and
        kinematic plants run the stretch in one compiled call where they can
        (:meth:`why_not_native`).
        """
        if log.k == 0 and log.rows == 0:
            log.instant()
        replans = controller.replans
        for _ in range(n):
            log.k += 1
            if replans:
                controller.at_step(self.t, self.q_feedback)
            self.step(controller, dt)
            if log.k % log.every == 0:
                log.instant()

    def check_step(self, dt: float) -> None:
        """Raise :class:`nhmm.errors.NhmmError` if the plant cannot advance by ``dt`` [s].

        Default: any dt (the continuous plants); the mujoco plant needs a whole number of
        physics steps.
        """
        return None

    def start_governed(
        self, gov: GovernedController, q0: np.ndarray, zeta0_ref: np.ndarray | None, dt: float
    ) -> float:
        """Reset for a run whose governor chooses λ within the plant's limits; returns λ(0).

        Only a plant with motors and contacts to limit has them (the mujoco plant).
        """
        raise NhmmError(f"the {self.name} plant has no limits for the governor to keep")

    def observe(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """What a run logs at an instant: (q, ζ, q_feedback); ζ is None for a plant that
        realizes ζr exactly (:attr:`zeta_is_reference`). Treat them as read-only.
        """
        return self.q, None if self.zeta_is_reference else self.zeta, self.q_feedback

    def torque_values(self) -> np.ndarray:
        """The motor torques of :meth:`torques`, in its order (an array)."""
        return np.array(list(self.torques().values()), dtype=float)

    def torques(self) -> dict[str, float]:
        """Motor torques [N m] of the last step by actuator name; {} for a plant without
        motors (the kinematic plant).
        """
        return {}

    def slip_summary(self) -> dict[str, float] | None:
        """The run's slip metrics (summary.json ``slip``); None for a plant without contacts."""
        return None

    def slip_now(self) -> dict[str, float]:
        """The latest slip sample by name (for recordings); {} without contacts."""
        return {}

    @property
    def robot_model(self) -> RobotModel | None:
        """The MuJoCo model (and its MJCF) the plant simulates or evaluates; None: none."""
        return None

    def mj_state(self) -> tuple[mujoco.MjModel, mujoco.MjData] | None:
        """The MuJoCo model and data that hold the current state (for MuJoCo's viewer);
        None for a plant that keeps its state elsewhere.
        """
        return None

    def body_poses(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Body poses (xpos (nbody−1, 3), xquat (nbody−1, 4) wxyz, world excluded) of the
        current state, for viewers; None for a plant without bodies (the recorder then
        poses a model of its own).
        """
        return None
