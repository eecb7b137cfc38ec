"""Run a scenario on a plant, headless: the step loop, its checks and what it logs."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.governor import GovernedController
from nhmm.control.zhang_hirschorn import ZhangHirschorn
from nhmm.controllers import build_controller, initial_q
from nhmm.errors import NhmmError, ScenarioError, SimulationError
from nhmm.kinematics.ncs_arm import check_in_chart
from nhmm.metrics import governor_summary
from nhmm.plants import Plant, applied_perturbation, make_plant
from nhmm.result import RunResult
from nhmm.scenario import Scenario
from nhmm.state import NQ, NZETA, Q_NAMES, ZETA_NAMES, Q

if TYPE_CHECKING:
    from nhmm.recording.session import RecordOptions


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


class LineProgress:
    """Progress for a stderr that is not a terminal: a plain line every ``every_s`` of wall
    time (and at the end), e.g. ``paper_7_1_arm_ncs: 3.2 / 20 s simulated (16%), 1.0 s wall``.
    """

    def __init__(self, name: str, steps: int, dt: float, every_s: float = 5.0) -> None:
        self.name, self.steps, self.dt, self.every_s = name, steps, dt, every_s
        self.n = 0
        self.t0 = self.last = time.perf_counter()

    def update(self, n: int) -> None:
        self.n += n
        now = time.perf_counter()
        if now - self.last >= self.every_s:
            self.last = now
            self._line(now)

    def _line(self, now: float) -> None:
        done, total = self.n * self.dt, self.steps * self.dt
        pct = 100.0 * self.n / max(self.steps, 1)
        print(
            f"{self.name}: {done:.4g} / {total:.4g} s simulated ({pct:.0f}%), "
            f"{now - self.t0:.1f} s wall",
            file=sys.stderr,
            flush=True,
        )

    def close(self) -> None:
        self._line(time.perf_counter())


def check_state(t: float, q: np.ndarray, zeta: np.ndarray, has_arm: bool) -> None:
    """Stop a run whose state is non-finite, or whose arm left its chart (θ1, θ2 ∉ (−π/2, π/2)).

    Every plant is checked the same way at each logged instant, so a mujoco arm that falls
    over stops the run as the kinematic plant's chart does (not status "ok")."""
    values = q.tolist() + zeta.tolist()  # a dozen numbers: plain floats beat numpy here
    if not all(map(math.isfinite, values)):
        bad = [n for n, v in zip(Q_NAMES + ZETA_NAMES, values, strict=True) if not math.isfinite(v)]
        raise SimulationError(f"the state turned non-finite ({', '.join(bad)})")
    if has_arm:
        check_in_chart(values[Q.THETA1], values[Q.THETA2])


def simulate(
    sc: Scenario,
    *,
    plant: str | None = None,
    duration: float | None = None,
    progress: bool | str | None = None,
    record_dir: Path | None = None,
    record: RecordOptions | None = None,
) -> RunResult:
    """Run a scenario headless.

    Args:
        sc: The validated scenario.
        plant: Plant name overriding the file's (``nhmm.plants.PLANTS``).
        duration: Simulated time [s] overriding the file's.
        progress: Show a progress bar on stderr (default: when stderr is a terminal);
            ``"lines"``: a line every 5 s of wall time (for logs and pipes).
        record_dir: Write the scenario's recordings (MCAP, Rerun) here; None records nothing.
        record: Overrides of the scenario's ``[record]`` section.

    Returns:
        The run's logged arrays; ``status`` is not "ok" when the run stopped
        early (an error in the run or Ctrl-C); the arrays then hold what was done.
    """
    plant_name = sc.plant if plant is None else plant
    T = sc.duration if duration is None else duration
    if not (T > 0 and math.isfinite(T)):
        raise ScenarioError(f"duration {T!r}: must be a finite number > 0")
    controller = build_controller(sc, plant_name)
    check_step(sc, controller, plant_name)
    dt = step_of(sc, plant_name)
    log_every = round((sc.integration.log_dt or dt) / dt)
    steps = math.ceil(T / dt - 1e-9)
    n_log = steps // log_every + 1
    step_key = "integration.dt" if plant_name in CONTINUOUS_PLANTS else "integration.control_dt"
    if steps > MAX_STEPS:
        raise ScenarioError(
            f"scenario '{sc.name}': duration {T} s with key '{step_key}' = {dt} s is "
            f"{steps:.3g} steps; at most {MAX_STEPS:.0e} are allowed (a longer step or a shorter "
            "duration)"
        )
    if n_log > MAX_LOG_SAMPLES:
        raise ScenarioError(
            f"scenario '{sc.name}': key 'integration.log_dt' = {log_every * dt} s logs "
            f"{n_log:.3g} samples over {T} s; at most {MAX_LOG_SAMPLES:.0e} are allowed"
        )
    the_plant = make_plant(plant_name, sc)
    check_plant_step(the_plant, dt, sc)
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
    session = None
    if record_dir is not None or (record is not None and record.view):
        from nhmm.recording.session import RecordingSession

        session = RecordingSession(
            sc, the_plant, controller, record_dir, record, log_dt=log_every * dt
        )

    t_log = np.full(n_log, np.nan)
    q_log = np.full((n_log, NQ), np.nan)
    z_log = np.full((n_log, NZETA), np.nan)
    zr_log = np.full((n_log, NZETA), np.nan)
    zrd_log = np.full((n_log, NZETA), np.nan)
    tau_names = list(the_plant.torques())
    tau_log = np.full((n_log, len(tau_names)), np.nan)
    gov = controller if isinstance(controller, GovernedController) else None
    gov_log = np.full((n_log if gov is not None else 0, 2), np.nan)  # λ, the law's clock s
    status = "ok"
    show = sys.stderr.isatty() if progress is None else progress
    bar: Any = None
    if show == "lines":
        bar = LineProgress(sc.name, steps, dt)
    elif show:
        from tqdm import tqdm

        bar = tqdm(total=steps, unit="step", desc=sc.name, file=sys.stderr, mininterval=0.5)
    i_log = 0
    k = 0

    def log() -> None:
        nonlocal i_log
        t = the_plant.t
        # ζ̇r along the actual motion, as the dynamic controller sees it (ζ = ζr if kinematic)
        q, actual, q_feedback = the_plant.observe()
        zr, zrd = controller.reference(t, q_feedback, actual)
        t_log[i_log] = t
        q_log[i_log] = q
        z_log[i_log] = zr if actual is None else actual
        zr_log[i_log] = zr
        zrd_log[i_log] = zrd
        if tau_names:
            tau_log[i_log] = the_plant.torque_values()
        if gov is not None:
            s_now, lam_now = gov.clock.at(t)
            gov_log[i_log] = lam_now, s_now
        i_log += 1
        check_state(t, q, z_log[i_log - 1], has_arm)
        if session is not None:
            session.write(i_log - 1, t, q, z_log[i_log - 1], zr, zrd)

    has_arm = sc.arm is not None
    replans = controller.replans  # a part re-plans from measurements (at_step)
    wall0 = time.perf_counter()
    try:
        log()
        for k in range(1, steps + 1):
            if replans:
                controller.at_step(the_plant.t, the_plant.q_feedback)
            the_plant.step(controller, dt)
            if k % log_every == 0:
                log()
                if bar is not None:
                    bar.update(log_every)
    except NhmmError as err:
        status = f"error at t = {the_plant.t:.6g} s: {err}"
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as err:
        status = (
            f"error at t = {the_plant.t:.6g} s: numerical failure "
            f"({type(err).__name__}: {err}); the state is likely huge or non-finite"
        )
    except KeyboardInterrupt:
        status = f"interrupted at t = {the_plant.t:.6g} s"
    finally:
        if bar is not None:
            bar.close()
        if session is not None:
            session.close()
    wall = time.perf_counter() - wall0
    n = i_log
    extra: dict[str, Any] = {}
    slip = the_plant.slip_summary()
    if slip is not None:
        extra["slip"] = slip
    perturbation = applied_perturbation(sc, plant_name)
    if perturbation is not None:
        extra["perturbation"] = perturbation
    if gov is not None and n:
        extra["governor"] = governor_summary(sc, gov, float(t_log[n - 1]), gov_log[:n])
    if session is not None:
        extra["recordings"] = [p.name for p in session.paths]
    return RunResult(
        scenario=sc,
        plant=plant_name,
        duration_s=float(t_log[n - 1]) if n else 0.0,
        dt=dt,
        steps=k if status == "ok" else max(k - 1, 0),
        wall_s=wall,
        t=t_log[:n],
        q=q_log[:n],
        zeta=z_log[:n],
        zeta_ref=zr_log[:n],
        zeta_ref_dot=zrd_log[:n],
        torque=tau_log[:n],
        torque_names=tau_names,
        status=status,
        extra=extra,
        governor=gov_log[:n] if gov is not None else None,
    )
