"""One physics step of the mujoco plant on the reference path (NumPy), the twin of
:meth:`.compiled.step_kernels.StepKernels.advance`: ``mj_step1``, the J̇q̇ compensation
(:mod:`.mujoco.rolling`) and the control, ``mj_step2``, then the checks and the slip metrics.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from nhmm.control.dynamic import Starred, starred_terms
from nhmm.plants.mujoco.divergence import check_upright, stop_diverged, unstable_count
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.rolling import Contacts, RollingCompensator
from nhmm.plants.mujoco.slip import SlipMeter
from nhmm.plants.mujoco.stepper import StepPlant

if TYPE_CHECKING:
    from nhmm.control.base import RobotController
    from nhmm.control.governor import GovernedController


class ReferenceStep:
    """The reference path's physics step (a :class:`.stepper.Stepper`) of one model.

    Args:
        model: The plant's model.
        index: Its named indices (which bodies roll).
    """

    def __init__(self, model: mujoco.MjModel, index: ModelIndex) -> None:
        self.compensator = RollingCompensator(model, index.rolling_bodies)

    def reset(self) -> None:
        """Forget the compensator's last rows."""
        self.compensator.reset()

    def slip_meter(self, n: ModelIndex, elliptic: bool) -> SlipMeter:
        """A fresh slip meter."""
        return SlipMeter(n, elliptic)

    def starred_terms(self, plant: StepPlant, zeta: np.ndarray) -> Starred:
        """:meth:`.plant.MujocoPlant.starred` (:func:`nhmm.control.dynamic.starred_terms`)."""
        G, gdz = plant.G_and_Gdot(zeta)
        acts = plant.motors.actuators
        return starred_terms(plant.model, plant.data, G[:, plant.active], gdz, acts, plant.B)

    def torque_step(
        self,
        plant: StepPlant,
        controller: RobotController,
        gov: GovernedController | None,
        dt: float,
    ) -> Callable[[], None]:
        """The control of one step: the exact-linearization torque (governed by ``gov``,
        :mod:`.governor.governing`), held over the control step.
        """
        return lambda: reference_torque(plant, controller, gov, dt)

    def advance(self, plant: StepPlant, control: Callable[[], None] | None, measure: bool) -> None:
        """One physics step on the reference path: ``mj_step1``, the J̇q̇ compensation and
        ``control`` (which sets ``ctrl``), ``mj_step2``, then the divergence checks and, if
        ``measure``, the slip metrics (:meth:`.plant.MujocoPlant.advance` says which raise).
        """
        m, d = plant.model, plant.data
        t0 = d.time
        mujoco.mj_step1(m, d)
        c = Contacts.of(d) if (measure or plant.compensate) else None
        if plant.compensate:
            self.compensator(m, d, c)
        if control is not None:
            control()
        mujoco.mj_step2(m, d)
        if d.time <= t0 or (
            (measure or control is not None) and unstable_count(d) > plant.unstable
        ):
            stop_diverged(d, t0, plant.unstable)
        if measure:
            assert c is not None and isinstance(plant.slip, SlipMeter)
            plant.slip.measure(d, c)
            if plant.index.has_platform:
                check_upright(d, plant.index.chassis)


def reference_torque(
    plant: StepPlant, controller: RobotController, gov: GovernedController | None, dt: float
) -> None:
    """Set ``ctrl`` to the step's torque: read ζ and q, the starred terms, the law's
    (ζr, ζ̇r) (or the governor's choice, :meth:`.Governing.torque`), the solve.
    """
    assert plant.dynamic is not None
    z, q, a = plant.read_zeta(), plant.q_feedback, plant.active
    s = plant.starred(z)
    if gov is not None:
        tau = plant.governing.torque(gov, s, q, z, dt)
    else:
        ref, ref_dot = controller.reference(plant.t, q, z)
        tau = plant.dynamic.torque(s, z[a], ref[a], ref_dot[a])
    plant.data.ctrl[plant.motors.actuators] = plant.sensing.command(tau)
