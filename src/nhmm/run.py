"""Run a scenario on a plant, headless: the step loop, its checks and what it logs."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm import run_plan
from nhmm.control.governor import GovernedController
from nhmm.controllers import build_controller
from nhmm.errors import NhmmError
from nhmm.metrics import governor_summary
from nhmm.native_run import NativeRun, Robot, native_capable
from nhmm.plants import applied_perturbation, make_plant
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.result import RunResult
from nhmm.run_plan import check_plant_step, check_state, failure_status, plan_steps, start
from nhmm.scenario import Scenario
from nhmm.state import NQ, NZETA

if TYPE_CHECKING:
    from nhmm.recording.session import RecordingSession, RecordOptions


class LineProgress:
    """Progress for a stderr that is not a terminal: a plain line every ``every_s`` of wall
    time (and at the end), e.g. ``paper_7_1_arm_ncs: 3.2 / 20 s simulated (16%), 1.0 s wall
    since start``: the wall time since the run began, building the controller and compiling
    (numba, the first run after an install) included. summary.json's ``wall_s`` (the
    table's ``wall, stepping [s]``) counts the stepping loop only.
    """

    def __init__(self, name: str, steps: int, dt: float, every_s: float = 5, t0: float = 0) -> None:
        self.name, self.steps, self.dt, self.every_s = name, steps, dt, every_s
        self.n = 0
        self.last = time.perf_counter()
        self.t0 = t0 or self.last  # perf_counter() when the run began (default: now)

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
            f"{now - self.t0:.1f} s wall since start (setup and compiling included)",
            file=sys.stderr,
            flush=True,
        )

    def close(self) -> None:
        self._line(time.perf_counter())


def simulate(
    sc: Scenario,
    *,
    plant: str | None = None,
    duration: float | None = None,
    progress: bool | str | None = None,
    record_dir: Path | None = None,
    record: RecordOptions | None = None,
    platform_law: Any = None,
    arm_law: Any = None,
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
        platform_law, arm_law: A law given in Python in place of the part's
            ``controller`` table: ``f(t, x) -> (u1, u2)`` in the part's chained
            coordinates, an ``nhmm.ChainedLaw``, an ``nhmm.QLaw`` or a part controller
            (docs/guide/own_law.md).

    Returns:
        The run's logged arrays; ``status`` is not "ok" when the run stopped
        early (an error in the run or Ctrl-C); the arrays then hold what was done.
    """
    called = time.perf_counter()  # the progress line's "since start"
    plant_name = sc.plant if plant is None else plant
    controller = build_controller(sc, plant_name, platform_law=platform_law, arm_law=arm_law)
    dt, log_every, steps, n_log = plan_steps(sc, controller, plant_name, duration)
    the_plant = make_plant(plant_name, sc)
    check_plant_step(the_plant, dt, sc)
    start(sc, plant_name, controller, the_plant, dt)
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
        bar = LineProgress(sc.name, steps, dt, t0=called)
    elif show:
        from tqdm import tqdm

        bar = tqdm(total=steps, unit="step", desc=sc.name, file=sys.stderr, mininterval=0.5)
    if native_capable(the_plant, controller) is None:
        assert isinstance(the_plant, MujocoPlant)
        robot = Robot(sc, controller, the_plant, dt, log_every, steps, n_log)
        return _native(robot, bar, session)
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
    except (NhmmError, ArithmeticError, ValueError, np.linalg.LinAlgError) as err:
        status = failure_status(err, the_plant.t)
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
    if events := controller.events():  # e.g. when each correction started
        clock = gov_log[:n, 1] if gov is not None else None
        extra["events"] = run_plan.run_clock_events(events, t_log[:n], clock)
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
        outcome=status,
        extra=extra,
        governor=gov_log[:n] if gov is not None else None,
    )


NATIVE_STRETCH_S = 0.25
"""Simulated time [s] a native run goes between progress updates (and Ctrl-C checks)."""
RECORDED_STRETCH_S = 0.1
"""The same for a recorded run: what it hands its recorders at once (what a kill -9 can
lose is at most two such stretches queued, the one being written and the writers' last
0.5 s chunk)."""
SWITCH_S = 5e-5
"""Python's GIL switch interval while a native run records (default 5 ms): the compiled
steps run without the GIL, and at the end of each stretch the run needs it back from the
recorders' thread; with 5 ms that wait cost 1.21× the unrecorded run, with 50 µs 1.07×
(7.1 NCS, MCAP + RRD at 100 Hz, medians of 5; restored after the run)."""


def _native(robot: Robot, bar: Any, session: RecordingSession | None) -> RunResult:
    """:func:`simulate` of a run whose every step is compiled (:mod:`nhmm.native_run`):
    the same result, in stretches of :data:`NATIVE_STRETCH_S`. A recorded run hands the
    recorders its recorded rows after each stretch (they draw the frames on their thread,
    :meth:`.RecordingSession.write_logged`), or, with MuJoCo's viewer watching, stops at
    each recorded instant for it."""
    paths = None if session is None else session.paths
    if session is not None and not session.recorders:  # nothing to record (--no-record)
        session.close()
        session = None
    per_frame = session is not None and not session.from_log
    every = session.every if session is not None else 0
    run = NativeRun([robot], record_every=every if session is not None and not per_frame else 0)
    span = NATIVE_STRETCH_S if session is None else RECORDED_STRETCH_S
    stretch = max(robot.log_every, round(span / robot.dt))
    if per_frame:
        stretch = every * robot.log_every
    wall0 = time.perf_counter()
    status = None
    sent = 0  # recorded rows handed to the recorders
    switch = sys.getswitchinterval()
    if session is not None:  # the recorders' thread hands the GIL back within SWITCH_S
        sys.setswitchinterval(SWITCH_S)
    try:
        k = 0
        run.advance(until=0)  # the first logged instant
        while True:
            if session is not None:
                sent = _record(run, session, per_frame, sent)
            if run.finished:
                break
            k += stretch
            run.advance(until=k)
            if bar is not None:
                bar.update(min(k, robot.steps) - bar.n)
    except KeyboardInterrupt:
        status = f"interrupted at t = {robot.plant.t:.6g} s"
    except NhmmError as err:  # a recorder that failed
        status = failure_status(err, robot.plant.t)
    finally:
        sys.setswitchinterval(switch)
        if bar is not None:
            bar.close()
        if session is not None:
            session.close()
    res = run.results(time.perf_counter() - wall0)[0]
    if status is not None and res.status == "ok":
        res.status = status
    if paths is not None:
        res.extra["recordings"] = [p.name for p in paths]
    return res


def _record(run: NativeRun, session: RecordingSession, per_frame: bool, sent: int) -> int:
    """Hand the rows recorded since ``sent`` to the session; returns the new count. A row
    whose state check failed is not recorded (as :func:`simulate` checks before it
    records)."""
    last = int(run.logged[0]) - 1 - (int(run.native.status[0]) == run.native.k.LOG_STATE)
    if last < 0:
        return sent
    if per_frame:
        if last % session.every == 0 and last // session.every >= sent:
            session.write(last, *(a[last, 0] for a in run.logs[:5]))
            return last // session.every + 1
        return sent
    upto = last // session.every + 1
    if upto > sent:
        rows = np.arange(sent, upto) * session.every
        names = ("t", "q", "zeta", "zeta_ref", "zeta_ref_dot", "torque")
        data = {n: a[rows, 0].copy() for n, a in zip(names, run.logs, strict=True)}
        data["qpos"] = run.rec[1][sent:upto, 0].copy()
        data["slip"] = run.rec[2][sent:upto, 0].copy()
        session.write_logged(data)
    return upto
