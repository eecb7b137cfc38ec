"""Run a scenario on a plant, headless: the step loop, its checks and what it logs.

One loop (:func:`simulate`) for every plant: it hands the plant stretches of control
steps (:meth:`nhmm.plants.base.Plant.run_steps`: the Python loop by default, one compiled
call per stretch where the mujoco plant can) and the log they go to
(:class:`nhmm.run_log.RunLogger`), between progress updates and Ctrl-C checks.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm.controllers import build_controller
from nhmm.errors import NhmmError
from nhmm.metrics import governor_summary
from nhmm.plants import applied_perturbation, make_plant
from nhmm.result import RunResult
from nhmm.run_log import RunLogger
from nhmm.run_plan import check_plant_step, failure_status, plan_steps, run_clock_events, start
from nhmm.scenario import Scenario

if TYPE_CHECKING:
    from nhmm.recording.session import RecordOptions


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
        """Count ``n`` more control steps done; report if ``every_s`` passed since the last line."""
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
        """Report the last line (the run's end)."""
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
        platform_law: A law given in Python in place of the platform's ``controller``
            table: ``f(t, x) -> (u1, u2)`` in the part's chained coordinates, an
            ``nhmm.ChainedLaw``, an ``nhmm.QLaw`` or a part controller
            (docs/guide/own_law.md).
        arm_law: The same for the arm.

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
    paths = None if session is None else session.paths
    if session is not None and not session.recorders:  # nothing to record (--no-record)
        session.close()
        session = None
    per_frame = session is not None and not session.from_log
    log = RunLogger(the_plant, controller, n_log, log_every, sc.arm is not None, session, per_frame)
    status = "ok"
    show = sys.stderr.isatty() if progress is None else progress
    bar: Any = None
    if show == "lines":
        bar = LineProgress(sc.name, steps, dt, t0=called)
    elif show:
        from tqdm import tqdm

        bar = tqdm(total=steps, unit="step", desc=sc.name, file=sys.stderr, mininterval=0.5)
    # the stretches between progress updates (and Ctrl-C checks; a viewer: each frame)
    stretch = max(log_every, round((STRETCH_S if session is None else RECORDED_STRETCH_S) / dt))
    if per_frame and session is not None:
        stretch = session.every * log_every
    switch = sys.getswitchinterval()
    if session is not None and the_plant.why_not_native(controller) is None:
        sys.setswitchinterval(SWITCH_S)  # the recorders' thread hands the GIL back sooner
    wall0 = time.perf_counter()
    try:
        n = 0  # the first call logs the start
        while True:
            the_plant.run_steps(controller, dt, n, log)
            if bar is not None and n:
                bar.update(n)
            if log.k >= steps:
                break
            n = min(stretch, steps - log.k)
    except (NhmmError, ArithmeticError, ValueError, np.linalg.LinAlgError) as err:
        status = failure_status(err, the_plant.t)
    except KeyboardInterrupt:
        status = f"interrupted at t = {the_plant.t:.6g} s"
    finally:
        sys.setswitchinterval(switch)
        if bar is not None:
            bar.close()
        if session is not None:
            session.close()
    wall = time.perf_counter() - wall0
    n = log.rows
    k = log.k
    gov = log.gov
    extra: dict[str, Any] = {}
    slip = the_plant.slip_summary()
    if slip is not None:
        extra["slip"] = slip
    perturbation = applied_perturbation(sc, plant_name)
    if perturbation is not None:
        extra["perturbation"] = perturbation
    if gov is not None and n:
        extra["governor"] = governor_summary(sc, gov, float(log.t[n - 1]), log.governor[:n])
    if events := controller.events():  # e.g. when each correction started
        clock = log.governor[:n, 1] if gov is not None else None
        extra["events"] = run_clock_events(events, log.t[:n], clock)
    if paths is not None:
        extra["recordings"] = [p.name for p in paths]
    return RunResult(
        scenario=sc,
        plant=plant_name,
        duration_s=float(log.t[n - 1]) if n else 0.0,
        dt=dt,
        steps=k if status == "ok" else max(k - 1, 0),
        wall_s=wall,
        t=log.t[:n],
        q=log.q[:n],
        zeta=log.zeta[:n],
        zeta_ref=log.zeta_ref[:n],
        zeta_ref_dot=log.zeta_ref_dot[:n],
        torque=log.torque[:n],
        torque_names=log.torque_names,
        outcome=status,
        extra=extra,
        governor=log.governor[:n] if gov is not None else None,
    )


STRETCH_S = 0.25
"""Simulated time [s] a run goes between progress updates (and Ctrl-C checks in a
compiled stretch)."""
RECORDED_STRETCH_S = 0.1
"""The same for a recorded run: what a compiled stretch hands its recorders at once (what
a kill -9 can lose is at most two such stretches queued, the one being written and what
each writer has not flushed: MCAP's last 0.5 s chunk, Rerun's last 2 s or 0.25 s of wall
time)."""
SWITCH_S = 5e-5
"""Python's GIL switch interval while a compiled run records (default 5 ms): the compiled
steps run without the GIL, and at the end of each stretch the run needs it back from the
recorders' thread; with 5 ms that wait cost 1.21× the unrecorded run, with 50 µs 1.07×
(7.1 NCS, MCAP + RRD at 100 Hz, medians of 5; restored after the run)."""
