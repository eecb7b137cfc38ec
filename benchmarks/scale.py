"""Benchmarks of issue 27: native coverage, every scenario's closed loop against raw MuJoCo,
a 10,000-run study projected from a timed sample, a recorded run's own peak memory.

``make bench`` calls these through ``benchmarks/run.py``; each also runs alone:
``python benchmarks/scale.py coverage | ratios [SECONDS REPEATS] | study [RUNS SECONDS
WORKERS] | memory [SECONDS] | model [REPEATS] | phases [RUNS SECONDS] | parquet [ROWS]``
prints its JSON.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from physics_in_motion import SPEC, at_rest, record, replay, replay_native

ROOT = Path(__file__).resolve().parents[1]
STUDY_10K = ROOT / "studies" / "arm_targets_7_1.toml"
STUDY_10K_RUN_S = 20.0
"""Simulated seconds of each run of the projected study (issue 27: 20 s each)."""


def ratio_stats(ratios: list[float]) -> dict[str, float | int]:
    """The median and the spread (min, max) of per-pair ratios (also ``run.py``'s)."""
    return {
        "median": statistics.median(ratios),
        "min": min(ratios),
        "max": max(ratios),
        "n": len(ratios),
    }


def _started(sc: Any) -> tuple[Any, Any, float]:
    """A scenario's controller and mujoco plant, at its start; and its control step [s]."""
    from nhmm.controllers import build_controller
    from nhmm.plants import make_plant
    from nhmm.run_plan import check_plant_step, plan_steps, start

    ctrl = build_controller(sc, "mujoco")
    dt, *_ = plan_steps(sc, ctrl, "mujoco", None)
    plant = make_plant("mujoco", sc)
    check_plant_step(plant, dt, sc)
    start(sc, "mujoco", ctrl, plant, dt)
    return ctrl, plant, dt


def bundled() -> list[Path]:
    return sorted((ROOT / "scenarios").glob("*.toml"))


def native_coverage() -> dict[str, Any]:
    """The share of bundled scenarios whose every step runs native on mujoco
    (:meth:`Plant.why_not_native` at the start is None), and why each other one does not
    (for a governed one, also why not with the governor off: whether its law is compiled)."""
    from nhmm.control.governor import GovernedController
    from nhmm.scenario import load_scenario

    why: dict[str, dict[str, str | None]] = {}
    for path in bundled():
        sc = load_scenario(path)
        ctrl, plant, _ = _started(sc)
        reason = plant.why_not_native(ctrl)
        laws = [getattr(part, "controller", None) for part in (sc.platform, sc.arm)]
        row: dict[str, str | None] = {
            "laws": " + ".join(str(getattr(c, "kind", "-")) for c in laws if c is not None),
            "why_not": reason,
        }
        if reason is not None and isinstance(ctrl, GovernedController):
            off = sc.with_overrides({"governor.enabled": False})
            ctrl_off, plant_off, _ = _started(off)
            row["ungoverned_why_not"] = plant_off.why_not_native(ctrl_off)
        why[path.stem] = row
    native = [k for k, v in why.items() if v["why_not"] is None]
    return {"native_coverage": len(native) / len(why), "native_scenarios": native, "why": why}


def closed_loop_ratios(seconds: float = 1.0, repeats: int = 3) -> dict[str, Any]:
    """Every bundled scenario's closed loop on mujoco over raw ``mj_step`` on its own
    trajectory, per physics step (:func:`closed_loop_ratio`); which path ran is said beside it."""
    return {p.stem: closed_loop_ratio(p, seconds, repeats) for p in bundled()}


def closed_loop_ratio(path: Path, seconds: float, repeats: int) -> dict[str, Any]:
    """One scenario's loop wall time of runs of 2D and D simulated seconds, differenced
    (setup cancels), over raw MuJoCo doing the same physics: the time inside ``mj_step1``
    and ``mj_step2`` over the closed loop's own physics steps of [D, 2D], called from
    compiled code with its ``ctrl`` and its rolling compensation between them, bit for bit
    its trajectory (:func:`physics_in_motion.replay_native`); ``repeats`` interleaved
    quadruples.

    Beside it, ``from_python``: the same over the replay's two calls made from Python
    (:func:`physics_in_motion.replay`: the binding's and the interpreter's cost per call
    in, as in a raw loop from Python, about 1 µs a step); ``at_rest``: the same loop time
    over D seconds of raw steps from the start state, the robot at rest (the definition
    until session 12); and ``motion_over_rest``: the compiled replay's cost over that,
    what MuJoCo itself does more in motion (this model's NoSlip solver runs to its cap in
    a third of the moving Astolfi arm's steps and converges in about 17 sweeps at rest:
    ``benchmarks/physics_in_motion.py``), less the Python loop's own cost.
    """
    from nhmm.run import simulate
    from nhmm.scenario import load_scenario

    sc = load_scenario(path)
    ctrl, plant, _ = _started(sc)
    m, d = plant.model, plant.data
    n_phys = round(seconds / m.opt.timestep)
    s0 = np.zeros(mujoco.mj_stateSize(m, SPEC))
    mujoco.mj_getState(m, d, s0, SPEC)
    trajectory = record(sc, seconds, 2 * seconds)

    def closed() -> float:
        long = simulate(sc, plant="mujoco", duration=2 * seconds, progress=False)
        short = simulate(sc, plant="mujoco", duration=seconds, progress=False)
        if not (long.completed and short.completed):
            raise RuntimeError(f"{path.stem}: {long.status} / {short.status}")
        return long.wall_s - short.wall_s

    # a run on the per-step path (no native table): MuJoCo's calls from Python
    raw_on = replay_native if trajectory.plant.native_run is not None else replay
    ratios, python, rest, motion = [], [], [], []
    for _ in range(repeats):
        same = raw_on(trajectory)
        from_python = replay(trajectory)
        still = at_rest(plant, s0, n_phys)
        loop = closed()
        ratios.append(loop / same)
        python.append(loop / from_python)
        rest.append(loop / still)
        motion.append(same / still)
    return {
        **ratio_stats(ratios),
        "native": plant.why_not_native(ctrl) is None,
        "from_python": ratio_stats(python),
        "at_rest": ratio_stats(rest),
        "motion_over_rest": ratio_stats(motion),
    }


def study_10k(
    runs: int = 200, seconds: float = STUDY_10K_RUN_S, workers: int = 2
) -> dict[str, Any]:
    """A timed sample of the first ``runs`` runs of ``studies/arm_targets_7_1.toml`` (its
    three laws in turn, as many draws as ``runs`` needs: the file has 24), ``seconds``
    each, on ``workers`` local workers, projected to 10,000 runs [h]; beside it the floor:
    the sample's physics steps at the raw ``mj_step`` cost measured before and after it
    (the median of both), spread over the workers, projected likewise.
    ``by_law_loop_wall_s``: each law's runs' stepping time (``summary.wall_s``; a study
    batches each law's compiled runs in a group of their own, ``simulate_batch(labels=
    ...)``, so a batched run's figure is an equal share of its own law's group);
    ``outside_loops_s``: the wall the loops do not explain, the sample's wall less its
    loops' sum over the workers."""
    import pyarrow.parquet as pq

    from nhmm.study.execute import execute
    from nhmm.study.spec import load_study

    # the file plans 24 draws x 3 laws = 72 runs: draw enough for ``runs`` (draw s depends on
    # the seed and s only, so the first 24 are the file's)
    samples = max(24, -(-runs // 3))
    text = STUDY_10K.read_text().replace("duration = 60.0", f"duration = {seconds}")
    text = text.replace("samples = 24\n", f"samples = {samples}\n")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "study.toml"
        path.write_text(text)
        plan = load_study(path)
        raw_before, h = raw_step_s(plan.scenario_of(plan.runs[0]))
        t0 = time.perf_counter()
        execute(plan, Path(tmp) / "out", workers=workers, limit=runs, progress=False)
        wall = time.perf_counter() - t0
        raw_after, _ = raw_step_s(plan.scenario_of(plan.runs[0]))
        rows = pq.read_table(Path(tmp) / "out" / "results.parquet").to_pylist()
    phys = sum(round(float(r["summary.duration_s"]) / h) for r in rows if not r["failed"])
    loops = sum(float(r.get("summary.wall_s") or 0.0) for r in rows)
    raw = statistics.median([raw_before, raw_after])
    scale = 10_000 / len(rows) / 3600.0
    return {
        "study_10k_projected_h": wall * scale,
        "study_10k_raw_floor_h": phys * raw / workers * scale,
        "study_10k_sample": {
            "runs": len(rows),
            "failed": sum(bool(r["failed"]) for r in rows),
            "seconds_each": seconds,
            "workers": workers,
            "wall_s": wall,
            "loop_wall_s": loops,
            "outside_loops_s": wall - loops / workers,
            "physics_steps": phys,
            "raw_mj_step_us": raw * 1e6,
            "by_law_loop_wall_s": {
                law: sum(float(r.get("summary.wall_s") or 0.0) for r in rows if r["law"] == law)
                for law in sorted({r["law"] for r in rows})
            },
            "by_law_runs": {
                law: sum(r["law"] == law for r in rows) for law in sorted({r["law"] for r in rows})
            },
        },
    }


def raw_step_s(sc: Any, steps: int = 2000) -> tuple[float, float]:
    """Raw ``mj_step`` cost of a scenario's mujoco model from its start [s a step] (the median
    of three loops) and the model's physics step [s]."""
    _, plant, _ = _started(sc)
    m, d = plant.model, plant.data

    def loop() -> float:
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        return (time.perf_counter() - t0) / steps

    return statistics.median(loop() for _ in range(3)), float(m.opt.timestep)


def peak_rss_mib(seconds: float = 10.0) -> float:
    """Peak RSS [MiB] of one child process that runs ``nhmm run paper_7_1_arm_ncs --plant
    mujoco`` for ``seconds`` with its recordings (MCAP, Rerun, plots): that child's own
    rusage (``os.wait4``), not ``RUSAGE_CHILDREN``, which holds the largest of every child
    waited for so far (a study's pool workers, the peer's process)."""
    with tempfile.TemporaryDirectory() as tmp:
        code = (
            "from nhmm.cli import main; import sys; "
            f"sys.exit(main(['run', 'paper_7_1_arm_ncs', '--plant', 'mujoco', "
            f"'--duration', '{seconds}', '--out', {tmp!r}]))"
        )
        proc = subprocess.Popen(
            [sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode:
            raise RuntimeError(f"the recorded run exited with {proc.returncode}")
    return usage.ru_maxrss / 1024.0


def model_build(repeats: int = 9) -> dict[str, Any]:
    """The full robot's model built by dm_control's text (``cached=False``) over the same
    model from the per-process spec (:func:`nhmm.model.build_model`): interleaved pairs,
    each a different perturbation (a cache of whole models would not help a study that
    varies the model); the two absolute medians beside [ms]."""
    from nhmm.kinematics.ncs_arm import GearRatios
    from nhmm.model import ModelScales, Parts, build_model

    build_model(Parts.BOTH, GearRatios(1.0, 1.0))  # the spec parsed once, as in a worker
    fresh, cached = [], []
    for i in range(repeats):
        args = (Parts.BOTH, GearRatios(1.0 + 1e-3 * i, 1.0), ModelScales(link_mass=1 + 0.01 * i))
        t0 = time.perf_counter()
        build_model(*args, cached=False)
        fresh.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        build_model(*args)
        cached.append(time.perf_counter() - t0)
    return {
        "model_build_fresh_over_cached": ratio_stats(
            [a / b for a, b in zip(fresh, cached, strict=True)]
        ),
        "model_build_fresh_ms": statistics.median(fresh) * 1e3,
        "model_build_cached_ms": statistics.median(cached) * 1e3,
    }


def run_phases(runs: int = 6, seconds: float = 2.0) -> dict[str, Any]:
    """Where a study run's time goes outside its loop [ms, medians over ``runs`` runs of
    ``studies/arm_targets_7_1.toml`` at ``seconds`` each, in this process, after one
    warm-up run]: the job (:func:`nhmm.study.jobs.run_job`) whole, its loop
    (``summary.wall_s``), and the controller, the plant (of which the model and the
    settling), the start and the summary, timed by wrapping those functions."""
    import nhmm.metrics
    import nhmm.plants.mujoco.plant as plant_mod
    import nhmm.run as run_mod
    from nhmm.plants.mujoco.configuration import Configuration
    from nhmm.study.jobs import jobs_of, run_job
    from nhmm.study.spec import load_study

    times: dict[str, list[float]] = {}

    def timed(owner: Any, name: str, key: str) -> None:
        fn = getattr(owner, name)

        def wrapper(*a: Any, **k: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                times.setdefault(key, []).append(time.perf_counter() - t0)

        setattr(owner, name, wrapper)

    timed(run_mod, "build_controller", "controller")
    timed(run_mod, "make_plant", "plant")
    timed(plant_mod, "build_model", "of_which_model")
    timed(Configuration, "_settle", "of_which_settle")
    timed(run_mod, "start", "start")
    timed(nhmm.metrics, "summarize", "summary")
    plan = load_study(STUDY_10K)
    jobs = list(jobs_of(plan, plan.runs[: runs + 1]))
    for job in jobs:
        job["scenario"]["duration"] = seconds
    run_job(jobs[0])
    times.clear()
    total, loop = [], []
    for job in jobs[1:]:
        t0 = time.perf_counter()
        row = run_job(job)
        total.append(time.perf_counter() - t0)
        loop.append(float(row["summary.wall_s"]))
    out = {"job": statistics.median(total) * 1e3, "loop": statistics.median(loop) * 1e3}
    out.update({k: statistics.median(v) * 1e3 for k, v in times.items()})
    return {"runs": runs, "seconds_each": seconds, "median_ms": out}


def results_cost(rows: int = 10_000, per_part: int = 4) -> dict[str, Any]:
    """What the results folder costs a study of ``rows`` runs [s]: rows appended as parts of
    ``per_part`` (a 2 s flush at two runs a second), the resume's ``done()`` over all of
    them, and the final ``consolidate()``; each row a copy of one real 7.1 row (about 100
    columns) with its own run id."""
    from nhmm.study.jobs import jobs_of, run_job
    from nhmm.study.results import Results
    from nhmm.study.spec import load_study

    plan = load_study(STUDY_10K)
    job = next(jobs_of(plan, plan.runs[:1]))
    job["scenario"]["duration"] = 0.05
    row = run_job(job)
    with tempfile.TemporaryDirectory() as tmp:
        res = Results(Path(tmp))
        t0 = time.perf_counter()
        for start in range(0, rows, per_part):
            part = range(start, min(rows, start + per_part))
            res.append([{**row, "index": i, "run_id": f"r{i:05d}"} for i in part])
        t1 = time.perf_counter()
        assert len(res.done()) == rows
        t2 = time.perf_counter()
        res.consolidate()
        t3 = time.perf_counter()
    return {
        "rows": rows,
        "columns": len(row),
        "append_s": t1 - t0,
        "append_ms_per_row": (t1 - t0) / rows * 1e3,
        "done_s": t2 - t1,
        "consolidate_s": t3 - t2,
    }


if __name__ == "__main__":
    what, *rest = sys.argv[1:] or ["coverage"]
    nums = [float(v) for v in rest]
    if what == "coverage":
        got: Any = native_coverage()
    elif what == "ratios":
        got = closed_loop_ratios(nums[0] if nums else 1.0, int(nums[1]) if len(nums) > 1 else 3)
    elif what == "study":
        args = (int(nums[0]), nums[1], int(nums[2])) if len(nums) == 3 else ()
        got = study_10k(*args)
    elif what == "model":
        got = model_build(int(nums[0]) if nums else 9)
    elif what == "phases":
        got = run_phases(int(nums[0]), nums[1]) if len(nums) == 2 else run_phases()
    elif what == "parquet":
        got = results_cost(int(nums[0])) if nums else results_cost()
    elif what == "memory":
        got = {"peak_rss_mib_recorded_10s": peak_rss_mib(nums[0] if nums else 10.0)}
    else:
        sys.exit(
            "usage: benchmarks/scale.py coverage | ratios [S R] | study [N S W] | memory [S] "
            "| model [R] | phases [N S] | parquet [ROWS]"
        )
    print(json.dumps(got, indent=1))
