"""The governor's cruise on the compiled paths: which governed runs cruise in compiled code,
and the per-step path's cruise (:mod:`..native.cruise` holds the arithmetic both paths run).

A governed run cruises in compiled code when every law is compiled (one that re-plans in
the law table) and each law on the clock predicts its jumps in the table (``time_to_jump``
the default inf, or ``kernel_time_to_jump``). Each law is evaluated at its own clock (s on
the clock, the run's t off it), ∂_sζr taken apart when a law on the clock depends on s, as
:meth:`.GovernedController.line` does (:func:`..native.cruise.governed_reference`); and
:meth:`.Governing.torque`'s early return is decided by λ, the governor's jump flag, σ
(braking matters), the laws' check, the last step's friction use and |τ₀|
(:mod:`..native.cruise`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from nhmm.control.base import PartController, RobotController, part_time_invariant
from nhmm.control.governor import PARTS, GovernedController
from nhmm.plants.mujoco.native import cruise
from nhmm.plants.mujoco.reference.step import reference_torque
from nhmm.plants.mujoco.stepper import StepPlant

if TYPE_CHECKING:
    from nhmm.plants.mujoco.compiled.step_kernels import StepKernels


def why_not_cruising(controller: GovernedController) -> str | None:
    """Why this governed controller's cruise cannot run in compiled code (every reason);
    None: it can.
    """
    why = []
    if controller.limits is None:
        why.append("its λ is fixed")
    for part_name, part in (("platform", controller.platform), ("arm", controller.arm)):
        name, kind = type(part).__name__, type(part)
        if getattr(part, "replans", False) and not getattr(part, "kernel_replans", False):
            why.append(f"its law {name} re-plans in Python")
        if part_name not in controller.parts:
            continue  # off the clock: not braked for
        in_python = getattr(kind, "time_to_jump", PartController.time_to_jump) is not (
            PartController.time_to_jump
        )
        if in_python and not getattr(part, "kernel_time_to_jump", False):
            why.append(f"its law {name} predicts jumps in Python (time_to_jump)")
    return "; ".join(why) or None


def cruise_laws(
    plant: StepPlant, controller: GovernedController, g: np.ndarray
) -> tuple[tuple[int, np.ndarray], tuple[int, np.ndarray]] | None:
    """The compiled laws of a governed controller that cruises in compiled code (else None),
    its cruise limits written into ``g`` (:mod:`..native.cruise`).
    """
    if why_not_cruising(controller) is not None:
        return None
    laws = RobotController(controller.platform, controller.arm).compiled_laws()
    if laws is not None:
        on = [part in controller.parts for part in PARTS]
        g[cruise.CLOCK] = (cruise.ON_PLATFORM if on[0] else 0) | (cruise.ON_ARM if on[1] else 0)
        parts = (controller.platform, controller.arm)
        varying = any(o and not part_time_invariant(p) for o, p in zip(on, parts, strict=True))
        g[cruise.VARYING] = 1.0 if varying else 0.0
        room, friction = plant.governing.cruise_limits()
        motors = room.shape[0]
        g[cruise.ROOM : cruise.ROOM + motors] = room
        g[cruise.ROOM + motors : cruise.ROOM + 2 * motors] = plant.governing.ranges()
        g[cruise.FRICTION] = friction
        lim, mg = controller.limits, plant.governing.margins
        assert lim is not None
        g[cruise.BRAKE], g[cruise.LAM_MIN], g[cruise.RATE] = lim.brake, lim.lam_min, lim.rate
        g[cruise.TORQUE_M], g[cruise.FRICTION_M] = mg.torque, mg.friction
        g[cruise.CRUISE_M] = mg.cruise
    return laws


def clock_in(gov: GovernedController, g: np.ndarray, dt: float | None = None) -> None:
    """The governor's clock, its ``jump_due`` flag and β̂ into ``g``; with ``dt`` (the control
    step [s]) its rate choice runs in compiled code too (:mod:`..native.govern`).
    """
    c = gov.clock
    g[cruise.T0], g[cruise.S0], g[cruise.LAM0], g[cruise.LAM_DOT] = c.t0, c.s0, c.lam0, c.lam_dot
    g[cruise.JUMP] = 1.0 if gov.jump_due[0] else 0.0
    g[cruise.BETA] = gov.brake_estimate[0]
    g[cruise.NATIVE] = 0.0 if dt is None else 1.0
    if dt is not None:
        g[cruise.DT] = dt


def clock_out(g: np.ndarray, gov: GovernedController) -> None:
    """``g``'s clock back into the governor (after compiled steps moved it)."""
    c = gov.clock
    c.t0, c.s0 = float(g[cruise.T0]), float(g[cruise.S0])
    c.lam0, c.lam_dot = float(g[cruise.LAM0]), float(g[cruise.LAM_DOT])
    gov.jump_due[0] = bool(g[cruise.JUMP] != 0.0)
    gov.brake_estimate[0] = float(g[cruise.BETA])
    gov.forget()


def cruise_or_govern(
    fast: StepKernels, plant: StepPlant, controller: GovernedController, dt: float
) -> None:
    """The control of a governed step on the per-step compiled path (after mj_step1): the
    compiled cruise where it holds (the native loop's :func:`..native.kernels._control`,
    the same calls), else the Python governor (:func:`.reference.step.reference_torque`).
    """
    g, d = fast.gov_state, plant.data
    t = float(d.time)
    clock_in(controller, g)
    acc = fast.acc.view(np.float64)
    laws = fast.laws
    assert laws is not None  # a governor that cruises in compiled code has compiled laws
    q = np.asarray(plant.q_feedback, dtype=float)
    if cruise.cruise_before(g, acc, plant.index.has_platform, t) and cruise.cruise_clear(
        g, laws.kinds, laws.platform, laws.arm, t, q
    ):
        mujoco.mj_fullM(fast.model, d, fast.ws.M)
        assert plant.dynamic is not None
        k = fast.k
        status = k.control(fast._mj, fast.par, fast._ws, fast._motors, fast._laws,
                           plant.dynamic.Km, t, g)  # fmt: skip
        if status == 0 and cruise.cruise_room(g, fast.ws.tau):
            controller.start_step(t, 0.0)
            return
    reference_torque(plant, controller, controller, dt)
