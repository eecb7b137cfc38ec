"""How the mujoco plant takes its physics steps: the :class:`Stepper` protocol.

A :class:`~nhmm.plants.mujoco.plant.MujocoPlant` picks one stepper when it is built and
hands it every physics step:

- :class:`~nhmm.plants.mujoco.reference.step.ReferenceStep`: the NumPy reference, the
  oracle of the tests (``compiled=False``, ``NHMM_COMPILED=0``, or numba absent);
- :class:`~nhmm.plants.mujoco.compiled.step_kernels.StepKernels`: the per-step numba
  kernels; a control step whose laws compile runs as one call of the native path
  (:mod:`.native`) where it loads, and a whole run does too (``why_not_native``,
  :meth:`~nhmm.plants.mujoco.plant.MujocoPlant.run_steps`).

The steppers read the plant through :class:`StepPlant`, the parts of it they use, so
they import nothing of :mod:`.plant` (which imports them).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.dynamic import Starred
from nhmm.control.governor import GovernedController
from nhmm.plants.mujoco.governor.governing import GovernedPlant, Governing
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.sensing import Sensing
from nhmm.plants.mujoco.slip import SlipMeter

if TYPE_CHECKING:  # the compiled path imports this module
    from nhmm.plants.base import RunLog
    from nhmm.plants.mujoco.compiled.slip import CompiledSlipMeter
    from nhmm.plants.mujoco.compiled.step_kernels import StepKernels
    from nhmm.plants.mujoco.native.group import NativeGroup


class StepPlant(GovernedPlant, Protocol):
    """The parts of a mujoco plant its steppers read (:class:`.plant.MujocoPlant` has them).

    Those of :class:`.governing.GovernedPlant` (which the governor reads) and these.
    """

    name: str
    arm_feedback: str
    compensate: bool
    B: np.ndarray
    sensing: Sensing
    unstable: int
    governing: Governing
    step_kernels: StepKernels | None
    native_run: tuple[RunLog, NativeGroup] | None

    @property
    def q_feedback(self) -> np.ndarray:
        """The configuration q (8,) the kinematic controller is given."""
        ...

    @property
    def zeta(self) -> np.ndarray:
        """ζ (4,) of the current state."""
        ...

    def G_and_Gdot(self, zeta: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """(G, Ġζ) at the current state."""
        ...

    def substeps(self, dt: float) -> int:
        """Physics steps per control step ``dt`` [s]."""
        ...


class Stepper(Protocol):
    """One path of the mujoco plant's physics step (this module's doc names the two)."""

    def reset(self) -> None:
        """Forget what the path keeps between steps (the compensator's last rows)."""
        ...

    def slip_meter(self, n: ModelIndex, elliptic: bool) -> SlipMeter | CompiledSlipMeter:
        """A fresh slip meter of this path (``elliptic``: elliptic friction cones)."""
        ...

    def advance(self, plant: StepPlant, control: Callable[[], None] | None, measure: bool) -> None:
        """One physics step: ``mj_step1``, the J̇q̇ compensation and ``control`` (which sets
        ``ctrl``), ``mj_step2``, the divergence checks and, if ``measure``, the slip metrics
        (:meth:`.plant.MujocoPlant.advance` says which raise).
        """
        ...

    def starred_terms(self, plant: StepPlant, zeta: np.ndarray) -> Starred:
        """Q*, B*, C*ζ + D* over the active ζ along ``zeta`` (after mj_step1/forward)."""
        ...

    def torque_step(
        self,
        plant: StepPlant,
        controller: RobotController,
        gov: GovernedController | None,
        dt: float,
    ) -> Callable[[], None]:
        """The control of one step (it sets the torque into ``ctrl``), held over the step."""
        ...
