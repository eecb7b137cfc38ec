"""What a run will do before it steps, and how it starts and ends: its step and log step
(checked against the laws and the plant), its start, the state checks at each logged
instant, and the status of a run that stopped. :func:`nhmm.run.simulate` and the
batched runs (:mod:`nhmm.run_batch`) share them.
"""

from __future__ import annotations

import math

import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.governor import GovernedController
from nhmm.control.zhang_hirschorn import ZhangHirschorn
from nhmm.controllers import initial_q
from nhmm.errors import NhmmError, ScenarioError, SimulationError
from nhmm.kinematics.ncs_arm import check_in_chart
from nhmm.plants import Plant
from nhmm.scenario import Scenario
from nhmm.state import Q_NAMES, ZETA_NAMES, Q

MAX_STEPS = 10_000_000
"""Most steps (of dt, or control_dt on mujoco) a run may take: about an hour of wall time."""
MAX_LOG_SAMPLES = 2_000_000
"""Most logged instants a run may keep in memory (about 400 MB of arrays)."""

CONTINUOUS_PLANTS = ("kinematic", "ideal")
"""Plants that integrate the continuous closed loop (controller at the RK4 stages) with dt."""


def step_of(sc: Scenario, plant_name: str) -> float:
    """The step a plant advances by: dt for the continuous plants, else control_dt (default dt)."""
    if plant_name in CONTINUOUS_PLANTS:
        return sc.integration.dt
    return sc.integration.control_dt or sc.integration.dt


def check_step(sc: Scenario, controller: RobotController, plant_name: str = "kinematic") -> None:
    """Refuse a step the scenario's laws cannot be resolved with, or that logging cannot use.

    The Zhang-Hirschorn bound applies where ``dt`` integrates the continuous law (the
    kinematic and ideal plants); the mujoco plant samples the law every ``control_dt``.
    """
    dt = step_of(sc, plant_name)
    if plant_name in CONTINUOUS_PLANTS and isinstance(controller.platform, ZhangHirschorn):
        hmax = controller.platform.max_step()
        if dt > hmax * (1 + 1e-9):
            raise ScenarioError(
                f"scenario '{sc.name}': key 'integration.dt' = {dt}: Zhang-Hirschorn with "
                f"k1 = {controller.platform.k1}, epsilon = {controller.platform.epsilon} needs "
                f"dt <= epsilon / k1 = {hmax:.6g} s to resolve its band"
            )
    log_dt = sc.integration.log_dt or dt
    ratio = log_dt / dt
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        key = (
            "integration.dt"
            if plant_name in CONTINUOUS_PLANTS
            else "integration.control_dt (or dt)"
        )
        raise ScenarioError(
            f"scenario '{sc.name}': key 'integration.log_dt' = {log_dt}: must be a whole "
            f"multiple of {key} = {dt} (ratio {ratio:.6g})"
        )


def check_plant_step(plant: Plant, dt: float, sc: Scenario | None = None) -> None:
    """Refuse a control step the plant cannot take (mujoco: a whole number of physics steps)."""
    try:
        plant.check_step(dt)
    except NhmmError as err:
        key = "integration.control_dt (default integration.dt)"
        where = f"scenario '{sc.name}': " if sc is not None else ""
        raise ScenarioError(f"{where}key '{key}' = {dt}: {err}") from None


def check_state(t: float, q: np.ndarray, zeta: np.ndarray, has_arm: bool) -> None:
    """Stop a run whose state is non-finite, or whose arm left its chart (θ1, θ2 ∉ (−π/2, π/2)).

    Every plant is checked the same way at each logged instant, so a mujoco arm that falls
    over stops the run as the kinematic plant's chart does (not status "ok").
    """
    values = q.tolist() + zeta.tolist()  # a dozen numbers: plain floats beat numpy here
    if not all(map(math.isfinite, values)):
        bad = [n for n, v in zip(Q_NAMES + ZETA_NAMES, values, strict=True) if not math.isfinite(v)]
        raise SimulationError(f"the state turned non-finite ({', '.join(bad)})")
    if has_arm:
        check_in_chart(values[Q.THETA1], values[Q.THETA2])


def plan_steps(
    sc: Scenario, controller: RobotController, plant_name: str, duration: float | None
) -> tuple[float, int, int, int]:
    """(step, log every so many steps, steps, logged instants) of a run; refuses a
    duration, step or log step the run cannot take.
    """
    T = sc.duration if duration is None else duration
    if not (T > 0 and math.isfinite(T)):
        raise ScenarioError(f"duration {T!r}: must be a finite number > 0")
    check_step(sc, controller, plant_name)
    dt = step_of(sc, plant_name)
    log_every = round((sc.integration.log_dt or dt) / dt)
    ratio = T / dt  # a float: inf for a duration near the float range (no int of it)
    step_key = "integration.dt" if plant_name in CONTINUOUS_PLANTS else "integration.control_dt"
    if not ratio - 1e-9 <= MAX_STEPS:
        raise ScenarioError(
            f"scenario '{sc.name}': duration {T} s with key '{step_key}' = {dt} s is "
            f"{ratio:.3g} steps; at most {MAX_STEPS:.0e} are allowed (a longer step or a shorter "
            "duration)"
        )
    steps = math.ceil(ratio - 1e-9)
    n_log = steps // log_every + 1
    if n_log > MAX_LOG_SAMPLES:
        raise ScenarioError(
            f"scenario '{sc.name}': key 'integration.log_dt' = {log_every * dt} s logs "
            f"{n_log:.3g} samples over {T} s; at most {MAX_LOG_SAMPLES:.0e} are allowed"
        )
    return dt, log_every, steps, n_log


def start(
    sc: Scenario, plant_name: str, controller: RobotController, the_plant: Plant, dt: float
) -> None:
    """Put the plant at the scenario's start (at the reference velocity where
    ``dynamics.start_at_reference``; a governed run at its largest λ(0)).
    """
    q0 = initial_q(sc)
    zeta0 = None
    try:
        if plant_name != "kinematic" and sc.dynamics.start_at_reference:
            zeta0 = controller.reference(0.0, q0)[0]
        if isinstance(controller, GovernedController) and controller.limits is not None:
            the_plant.start_governed(controller, q0, zeta0, dt)
        else:
            the_plant.reset(q0, zeta0)
    except NhmmError:
        raise
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as err:
        raise ScenarioError(
            f"scenario '{sc.name}': the run cannot start from its [platform] / [arm] start "
            f"({type(err).__name__}: {err})"
        ) from None


def failure_status(err: Exception, t: float) -> str:
    """The ``status`` of a run stopped at time t by ``err``."""
    if isinstance(err, NhmmError):
        return f"error at t = {t:.6g} s: {err}"
    return (
        f"error at t = {t:.6g} s: numerical failure ({type(err).__name__}: {err}); the state "
        "is likely huge or non-finite"
    )


def run_clock_events(
    events: dict[str, dict[str, list[float]]], t: np.ndarray, clock_s: np.ndarray | None
) -> dict[str, dict[str, list[float]]]:
    """The laws' events (:meth:`RobotController.events`) on the run's clock [s], rounded to
    1e-9 s: a governed run's laws see the clock s (``clock_s``, shape (N,), logged at the
    instants ``t``), mapped back to t by interpolating that log (s is nondecreasing).
    """

    def on_run(ts: list[float]) -> list[float]:
        if clock_s is not None and len(t):
            ts = np.interp(ts, clock_s, t).tolist()
        return [round(float(v), 9) for v in ts]

    return {part: {k: on_run(v) for k, v in ev.items()} for part, ev in events.items()}
