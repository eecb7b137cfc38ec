"""Benchmarks (``make bench``): how close the closed loop gets to raw MuJoCo.

Prints a table and writes ``benchmarks/results.json``. Every ratio is measured in one
process as REPEATS (≥ 5) interleaved pairs A, B, A, B, ...: each pair gives one ratio
B/A taken moments apart, so a change of the machine's load hits both sides alike, and
the result is ``{"median", "min", "max", "n"}`` of those ratios (:func:`paired`). Absolute
figures are given beside them for reference only: on a shared machine they move with
its load.

(a) raw ``mj_step`` of the full mobile manipulator (the limit);
(b) the mujoco plant's physics step (J̇q̇ compensation + slip metrics + PI servo);
(c) the closed loop: 7.1 NCS with exact linearization, control every 2 physics steps, a
    log every control step (the compiled path's native loop, nhmm.native_run);
(d) (c) with MCAP + Rerun recording at the default 100 Hz (wall, and CPU time of every thread);
(d') 64 such robots in one batch (nhmm.run_batch), on 1 and 2 threads, against raw
    mj_step and against MuJoCo's own threaded rollout of 64 robots (the machine's ceiling);
(e) the kinematic plant: one run, and batched over many initial conditions,
    against Peter Corke's Robotics Toolbox (``roboticstoolbox-python``) on the
    same Astolfi platform run, in its own environment (``.venv-peer``);
(f) a study of short mujoco runs with 1 and 2 local workers (scaling, overhead);
(g) issue 27's keys (``benchmarks/scale.py``): the share of bundled scenarios that run
    native, every scenario's closed loop against raw ``mj_step``, a sample of
    ``studies/arm_targets_7_1.toml`` projected to 10,000 runs beside its raw floor, and
    the peak RSS of a 10 s recorded 7.1 run (that child's own, ``os.wait4``).
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from nhmm.batch import simulate_platform_astolfi
from nhmm.control.astolfi import AstolfiLaw
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.recording.session import RecordOptions
from nhmm.run import simulate
from nhmm.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 5
CLOSED_LOOP_S = 5.0
"""Simulated seconds the closed-loop ratios difference out (runs of 2× and 1× it)."""
BATCH_ROBOTS = 64
BATCH_S = 0.5
BATCH_N = 10_000
BATCH_STEPS = 200
GOVERNOR_RUN_S = 5.0
MEMORY_RUN_S = 10.0
KINEMATIC_STEPS = 2000
SCENARIO_S = 2.0
"""Simulated seconds D of each scenario's differenced closed-loop runs (2D and D)."""
SCENARIO_REPEATS = REPEATS
STUDY_10K_RUNS = 200
"""Runs of the timed sample that ``study_10k_projected_h`` projects (issue 27: 200)."""
STUDY_10K_S = 20.0
QUICK = {
    "REPEATS": 1,
    "CLOSED_LOOP_S": 0.6,  # the native breakdown steps 700 control steps into a 2× run
    "BATCH_ROBOTS": 2,
    "BATCH_S": 0.02,
    "BATCH_N": 50,
    "BATCH_STEPS": 5,
    "GOVERNOR_RUN_S": 0.1,
    "MEMORY_RUN_S": 0.1,
    "KINEMATIC_STEPS": 20,
    "STUDY_RUNS": 2,
    "STUDY_REPEATS": 1,
    "STUDY_RUN_S": 0.1,
    "SCENARIO_S": 0.05,
    "SCENARIO_REPEATS": 1,
    "STUDY_10K_RUNS": 3,
    "STUDY_10K_S": 0.2,
}
"""``--quick OUT``: every measurement once, on tiny runs, written to OUT (not results.json):
what the test suite runs so that a broken benchmark is caught before ``make bench``. Its
numbers measure nothing."""


def wall(fn: Callable[[], object]) -> float:
    """Wall time of one call of fn [s]."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def ratio_stats(ratios: list[float]) -> dict[str, float | int]:
    """The median and the spread (min, max) of per-pair ratios (:func:`scale.ratio_stats`)."""
    if str(ROOT / "benchmarks") not in sys.path:
        sys.path.insert(0, str(ROOT / "benchmarks"))
    import scale

    return scale.ratio_stats(ratios)


def ratios_of(walls: dict[str, list[float]], num: str, den: str) -> dict[str, float | int]:
    """Per-repeat ratios walls[num][i] / walls[den][i] of interleaved repeats, as stats."""
    return ratio_stats([a / b for a, b in zip(walls[num], walls[den], strict=True)])


def paired(
    a: Callable[[], float], b: Callable[[], float], repeats: int | None = None
) -> dict[str, float | int]:
    """Stats of b()/a() over interleaved pairs (a, b, a, b, ...); each returns a cost."""
    ratios = []
    for _ in range(repeats or REPEATS):
        cost_a = a()
        ratios.append(b() / cost_a)
    return ratio_stats(ratios)


def median_rate(fn: Callable[[], object], count: int) -> float:
    """count / the median wall time of REPEATS calls (REPEATS is odd: = median of rates)."""
    return count / statistics.median(wall(fn) for _ in range(REPEATS))


def mujoco_rates() -> dict[str, Any]:
    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")
    plant = MujocoPlant(GearRatios(1.0, 1.0), Parts.BOTH)
    m, d = plant.model, plant.data
    n_phys = round(CLOSED_LOOP_S / m.opt.timestep)
    rates = np.array([0.5, 0.5, 0.0, 0.2])

    def raw():
        plant.reset(np.zeros(8))
        for _ in range(n_phys):
            mujoco.mj_step(m, d)

    def plant_step():
        plant.reset(np.zeros(8))
        for _ in range(n_phys):
            plant.physics_step(rates)

    cpu: dict[bool, list[float]] = {False: [], True: []}

    def closed(record: bool) -> Callable[[], float]:
        """The closed loop's wall time per D seconds simulated: runs of D and 2D seconds,
        difference taken, so that building the model and the recorders cancels out. The
        same difference of the process's CPU time (every thread: the recorders' too) goes
        to ``cpu[record]``: what recording costs when no core is free to overlap it."""

        def run(seconds: float) -> tuple[float, float]:
            with tempfile.TemporaryDirectory() as tmp:
                t0, c0 = time.perf_counter(), time.process_time()
                simulate(
                    sc,
                    plant="mujoco",
                    duration=seconds,
                    progress=False,
                    record_dir=Path(tmp) if record else None,
                    record=RecordOptions(),
                )
                return time.perf_counter() - t0, time.process_time() - c0

        def difference() -> float:
            (w2, c2), (w1, c1) = run(2 * CLOSED_LOOP_S), run(CLOSED_LOOP_S)
            cpu[record].append(c2 - c1)
            return w2 - w1

        return difference

    def timed(fn: Callable[[], None]) -> Callable[[], float]:
        return lambda: wall(fn)

    # interleaved: each repeat times every variant once, so a change of machine load
    # during the benchmark hits all of them alike (the ratios are what count)
    variants = {
        "raw_mj_step_per_s": timed(raw),
        "plant_step_per_s": timed(plant_step),
        "closed_loop_step_per_s": closed(False),
        "closed_loop_recording_step_per_s": closed(True),
    }
    walls: dict[str, list[float]] = {k: [] for k in variants}
    for _ in range(REPEATS):
        for k, fn in variants.items():
            walls[k].append(fn())
    out: dict[str, Any] = {"physics_timestep_s": m.opt.timestep}
    out.update({k: n_phys / statistics.median(w) for k, w in walls.items()})
    out["ratios"] = {
        "closed_loop_ratio_to_raw": ratios_of(walls, "closed_loop_step_per_s", "raw_mj_step_per_s"),
        "recording_overhead_ratio": ratios_of(
            walls, "closed_loop_recording_step_per_s", "closed_loop_step_per_s"
        ),
        "plant_step_ratio_to_raw": ratios_of(walls, "plant_step_per_s", "raw_mj_step_per_s"),
        "recording_cpu_ratio": ratio_stats(
            [a / b for a, b in zip(cpu[True], cpu[False], strict=True)]
        ),
    }
    t0 = time.perf_counter()
    simulate(sc, plant="mujoco", duration=10.0, progress=False)
    out["realtime_factor_7_1_mujoco"] = 10.0 / (time.perf_counter() - t0)
    return out


def snapshot(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """The full physics state (with the warm start), to time loops from one state."""
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    out = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, out, spec)
    return out


def restore(m: mujoco.MjModel, d: mujoco.MjData, state: np.ndarray) -> None:
    mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(m, d)


def closed_loop_breakdown(compiled: bool) -> dict[str, float]:
    """Where a control step of the 7.1 NCS closed loop goes [µs], measured on a live plant
    (1 ms control step = 2 physics steps of 0.5 ms), on the reference (NumPy) path (what
    the loop was before issue 12) or on the per-step kernels (the compiled path where the
    native one cannot load: no C compiler); the native path is off for both."""
    from nhmm.controllers import build_controller, initial_q
    from nhmm.plants import make_plant
    from nhmm.plants.mujoco.native.steps import NativeSteps

    os.environ["NHMM_COMPILED"] = "1" if compiled else "0"
    native_of = NativeSteps.of
    NativeSteps.of = classmethod(lambda cls, plants: None)  # type: ignore[method-assign,assignment]
    try:
        sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")
        ctrl = build_controller(sc)
        plant = make_plant("mujoco", sc)
        assert isinstance(plant, MujocoPlant)
        q0 = initial_q(sc)
        plant.reset(q0, ctrl.reference(0.0, q0)[0])
        for _ in range(200):
            plant.step(ctrl, 1e-3)
        m, d = plant.model, plant.data
        n = 500
        saved = snapshot(m, d)

        def per_call(fn: Callable[[], object]) -> float:
            """Median over REPEATS of the mean time of one call in a loop of n [µs], each
            loop from the same controlled state (uncontrolled, the arm falls over)."""

            def loop() -> None:
                restore(m, d, saved)
                for _ in range(n):
                    fn()

            return 1e6 / median_rate(loop, n)

        raw = per_call(lambda: (mujoco.mj_step(m, d), mujoco.mj_step(m, d)))
        bare = per_call(lambda: (plant.advance(None, False), plant.advance(None, False)))
        measured = per_call(lambda: (plant.advance(None, True), plant.advance(None, False)))
        step = per_call(lambda: plant.step(ctrl, 1e-3))
        mujoco.mj_step1(m, d)
        z = plant.read_zeta()

        def law() -> None:
            ctrl.forget()  # no memo: the law itself
            ctrl.reference(plant.t, plant.q_feedback, z)

        return {
            "raw_2_mj_step_us": raw,
            "compensation_and_checks_us": bare - raw,
            "slip_metrics_us": measured - bare,
            "control_us": step - measured,
            "of_which_starred_terms_us": per_call(lambda: plant.starred(z)),
            "of_which_kinematic_law_us": per_call(law),
        }
    finally:
        os.environ.pop("NHMM_COMPILED", None)
        NativeSteps.of = native_of  # type: ignore[method-assign]


def native_breakdown() -> dict[str, float]:
    """The native loop's control step [µs]: raw, the compiled step (mj_step1/2 and every
    kernel between them, one call, no log), and the loop with its log every step."""
    from nhmm.controllers import build_controller
    from nhmm.native_run import NativeRun, Robot
    from nhmm.plants import make_plant
    from nhmm.run_plan import plan_steps, start

    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")

    def robot() -> NativeRun:
        ctrl = build_controller(sc, "mujoco")
        plant = make_plant("mujoco", sc)
        start(sc, "mujoco", ctrl, plant, 1e-3)
        assert plant.why_not_native(ctrl) is None
        dt, every, steps, n_log = plan_steps(sc, ctrl, "mujoco", 2 * CLOSED_LOOP_S)
        return NativeRun([Robot(sc, ctrl, plant, dt, every, steps, n_log)])

    n = 500
    run = robot()
    run.advance(until=200)
    plant = run.robots[0].plant
    assert isinstance(plant, MujocoPlant)  # a benchmark of the mujoco plant's own paths
    m, d = plant.model, plant.data
    fast = plant.step_kernels
    assert fast is not None and fast.native is not None
    ids = np.zeros(1, dtype=np.int64)
    native = fast.native
    saved = snapshot(m, d)

    def steps() -> None:
        restore(m, d, saved)
        for _ in range(n):
            native.step(ids, 2)
        assert native.status[0] == 0

    def raw() -> None:
        restore(m, d, saved)
        for _ in range(n):
            mujoco.mj_step(m, d)
            mujoco.mj_step(m, d)

    runs = iter([robot() for _ in range(REPEATS)])

    def loop() -> None:
        next(runs).advance(until=n)

    per = {k: 1e6 / median_rate(f, n) for k, f in (("raw", raw), ("step", steps), ("loop", loop))}
    return {
        "raw_2_mj_step_us": per["raw"],
        "compiled_step_us": per["step"],
        "of_which_kernels_and_calls_us": per["step"] - per["raw"],
        "loop_with_log_us": per["loop"],
        "of_which_log_us": per["loop"] - per["step"],
    }


def batch_rates() -> dict[str, Any]:
    """BATCH_ROBOTS robots of 7.1 NCS (starts 1 mm apart) in one batch, 1 and 2 threads,
    against raw mj_step and MuJoCo's rollout of as many robots (1 and 2 threads): per
    robot physics step [µs] (REPEATS interleaved repeats)."""
    from mujoco import rollout

    from nhmm.run_batch import simulate_batch

    text = (ROOT / "scenarios" / "paper_7_1_arm_ncs.toml").read_text()
    scs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(BATCH_ROBOTS):
            p = Path(tmp) / f"r{i}.toml"
            p.write_text(text.replace("start = [0.0, 0.0, 0.0]", f"start = [0.0, {i * 1e-3}, 0.0]"))
            scs.append(load_scenario(p))
    plant = MujocoPlant(GearRatios(1.0, 1.0), Parts.BOTH)
    m, d = plant.model, plant.data
    plant.reset(np.zeros(8))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, s0, spec)
    init = np.tile(s0, (BATCH_ROBOTS, 1))
    n_roll = round(BATCH_S / m.opt.timestep)

    def batch(threads: int) -> float:
        res = simulate_batch(scs, duration=BATCH_S, threads=threads)
        assert all(r.completed for r in res), [r.status for r in res if not r.completed]
        return res[0].wall_s / (res[0].steps * 2)  # each run's share of the batch's wall

    def roll(threads: int) -> float:
        datas = [mujoco.MjData(m) for _ in range(threads)]
        with rollout.Rollout(nthread=threads) as r:
            t0 = time.perf_counter()
            r.rollout([m] * BATCH_ROBOTS, datas, init, nstep=n_roll)
            return (time.perf_counter() - t0) / (n_roll * BATCH_ROBOTS)

    def raw() -> float:
        plant.reset(np.zeros(8))
        t0 = time.perf_counter()
        for _ in range(n_roll):
            mujoco.mj_step(m, d)
        return (time.perf_counter() - t0) / n_roll

    runs: dict[str, list[float]] = {k: [] for k in ("raw", "b1", "b2", "r1", "r2")}
    for _ in range(REPEATS):
        runs["raw"].append(raw())
        runs["b1"].append(batch(1))
        runs["b2"].append(batch(2))
        runs["r1"].append(roll(1))
        runs["r2"].append(roll(2))
    med = {k: statistics.median(v) for k, v in runs.items()}
    return {
        "batched_closed_loop_ratio_to_raw": ratios_of(runs, "b1", "raw"),
        "batch_thread_scaling": ratios_of(runs, "b1", "b2"),
        "batched_closed_loop_ratio_to_mujoco_rollout": ratios_of(runs, "b1", "r1"),
        "mujoco_rollout_thread_scaling": ratios_of(runs, "r1", "r2"),
        "batch_robot_step_us_1_thread": med["b1"] * 1e6,
        "batch_robot_step_us_2_threads": med["b2"] * 1e6,
        "raw_mj_step_us": med["raw"] * 1e6,
        "mujoco_rollout_step_us_1_thread": med["r1"] * 1e6,
    }


def kinematic_rates() -> dict[str, Any]:
    """The kinematic plant: one run, and BATCH_N platforms batched, against the peer (its
    own process, the same Astolfi run), interleaved: batch, peer, batch, peer, ..."""
    sc = load_scenario(ROOT / "scenarios" / "paper_7_2_platform_astolfi.toml")
    steps = KINEMATIC_STEPS
    single = median_rate(lambda: simulate(sc, duration=steps * 1e-3, progress=False), steps)
    rng = np.random.default_rng(0)
    starts = np.column_stack((rng.uniform(-2, 2, (BATCH_N, 2)), rng.uniform(-2.5, 2.5, BATCH_N)))
    law = AstolfiLaw.from_poles(3, 1.0)
    py = os.environ.get("NHMM_PEER_PYTHON")
    have_peer = bool(py and Path(py).exists())
    batch_rates, peer_rates = [], []
    for _ in range(REPEATS):
        w = wall(lambda: simulate_platform_astolfi(starts, law, dt=1e-3, steps=BATCH_STEPS))
        batch_rates.append(BATCH_N * BATCH_STEPS / w)
        if have_peer:
            proc = subprocess.run(
                [str(py), str(ROOT / "benchmarks" / "peer_rtb.py"), "20"],
                capture_output=True,
                text=True,
                check=True,
            )
            peer_rates.append(json.loads(proc.stdout.strip().splitlines()[-1])["steps_per_s"])
    out: dict[str, Any] = {
        "kinematic_single_steps_per_s": single,
        "kinematic_batch_steps_per_s": statistics.median(batch_rates),
    }
    if have_peer:
        out["peer_steps_per_s"] = statistics.median(peer_rates)
        out["peer"] = "roboticstoolbox-python Unicycle"
        out["kinematic_batch_ratio_to_peer"] = ratio_stats(
            [a / b for a, b in zip(batch_rates, peer_rates, strict=True)]
        )
    else:
        out["peer_steps_per_s"] = None
        out["peer"] = "not installed (make bench installs .venv-peer)"
        out["kinematic_batch_ratio_to_peer"] = None
    return out


def scale_keys() -> dict[str, Any]:
    """Issue 27's keys (``benchmarks/scale.py``)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import scale

    coverage = scale.native_coverage()
    return {
        "native_coverage": coverage["native_coverage"],
        "native_coverage_why": coverage["why"],
        "closed_loop_ratio_to_raw_by_scenario": scale.closed_loop_ratios(
            SCENARIO_S, SCENARIO_REPEATS
        ),
        **scale.study_10k(STUDY_10K_RUNS, STUDY_10K_S, workers=2),
        "peak_rss_mib_recorded_10s": scale.peak_rss_mib(MEMORY_RUN_S),
    }


def mcap_encodings() -> dict[str, float]:
    """nhmm's JSON MCAP writer against the Foxglove SDK's on the same frames
    (``benchmarks/mcap_encoding.py``)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from mcap_encoding import measure

    return measure(REPEATS, 5.0 if REPEATS > 1 else 0.1)


STUDY_RUNS = 8
STUDY_REPEATS = REPEATS
STUDY_RUN_S = 5.0
STUDY = """
version = 1
name = "bench"
base = "feedback_7_1_arm"
plants = ["mujoco"]
samples = {runs}
seed = 1
duration = {duration}

[laws.feedback]

[vary."perturbation.a2"]
uniform = [0.99, 1.01]
"""


def study_rates() -> dict[str, Any]:
    """A study of STUDY_RUNS mujoco runs of STUDY_RUN_S s (7.1 arm, feedback law), with 1 and
    2 local workers, interleaved STUDY_REPEATS times: runs per second, the median ratio of
    adjacent 1- and 2-worker wall times, and the 1-worker study's wall time over the sum of
    its runs' own ``wall_s`` (the study machinery's overhead: processes, scenario
    parsing, model compiles, Parquet parts)."""
    import pyarrow.parquet as pq

    from nhmm.study.execute import execute
    from nhmm.study.spec import load_study

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        path.write_text(STUDY.format(runs=STUDY_RUNS, duration=STUDY_RUN_S))
        plan = load_study(path)
        walls: dict[int, list[float]] = {1: [], 2: []}
        overheads = []
        for rep in range(STUDY_REPEATS):  # interleaved: a change of load hits both
            for workers in (1, 2):
                out = Path(tmp) / f"w{workers}_{rep}"
                t0 = time.perf_counter()
                execute(plan, out, workers=workers, progress=False)
                walls[workers].append(time.perf_counter() - t0)
                if workers == 1:
                    rows = pq.read_table(out / "results.parquet").to_pylist()
                    inside = sum(float(r["summary.wall_s"]) for r in rows)
                    overheads.append(walls[1][-1] / inside)
    one, two = statistics.median(walls[1]), statistics.median(walls[2])
    return {
        "study_runs_per_s_1_worker": STUDY_RUNS / one,
        "study_runs_per_s_2_workers": STUDY_RUNS / two,
        "study_scaling_2_workers": ratio_stats(
            [a / b for a, b in zip(walls[1], walls[2], strict=True)]
        ),
        "study_overhead_ratio": ratio_stats(overheads),
    }


def governor_overhead() -> dict[str, Any]:
    """Wall time of a mujoco platform run governed over the same run ungoverned, where the
    governor never binds (traction 7.2: λ stays 1, the two runs are bit-identical): what
    the governor's own work costs. REPEATS interleaved pairs of 5 s runs."""
    sc = load_scenario(ROOT / "scenarios" / "traction_7_2_platform_astolfi.toml")
    off = sc.with_overrides({"governor.enabled": False})
    return {
        "governor_overhead_ratio": paired(
            lambda: simulate(off, duration=GOVERNOR_RUN_S, progress=False).wall_s,
            lambda: simulate(sc, duration=GOVERNOR_RUN_S, progress=False).wall_s,
        )
    }


RATIO_KEYS = (
    "closed_loop_ratio_to_raw",
    "recording_overhead_ratio",
    "recording_cpu_ratio",
    "plant_step_ratio_to_raw",
    "batched_closed_loop_ratio_to_raw",
    "batch_thread_scaling",
    "batched_closed_loop_ratio_to_mujoco_rollout",
    "mujoco_rollout_thread_scaling",
    "kinematic_batch_ratio_to_peer",
    "study_scaling_2_workers",
    "study_overhead_ratio",
    "governor_overhead_ratio",
    "creep_model_step_ratio",
)
"""The ratios: each {"median", "min", "max", "n"} of REPEATS interleaved pairs."""


def creep_model_cost() -> dict[str, Any]:
    """A raw step of the creep-free model (NoSlip 100 / 1e-15, issue 23) over one of the
    model before it (10 / 1e-9): ``benchmarks/creep.py``, REPEATS interleaved pairs."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from creep import creep_model_step_ratio

    got = creep_model_step_ratio(repeats=REPEATS, steps=2000 if REPEATS > 1 else 40)
    return {
        "creep_model_step_ratio": {k: got[k] for k in ("median", "min", "max")} | {"n": REPEATS}
    }


def main(argv: list[str]) -> None:
    out_path = ROOT / "benchmarks" / "results.json"
    if argv[:1] == ["--quick"] and len(argv) == 2:
        globals().update(QUICK)
        out_path = Path(argv[1])
        os.environ.pop("NHMM_PEER_PYTHON", None)
    elif argv:
        sys.exit("usage: benchmarks/run.py [--quick OUT.json]")
    creep_cost = creep_model_cost()
    issue27 = scale_keys()
    study = study_rates()
    gov = governor_overhead()
    batched = batch_rates()
    mj = mujoco_rates()
    kin = kinematic_rates()
    raw = mj["raw_mj_step_per_s"]
    ratios = {
        **mj.pop("ratios"),
        "kinematic_batch_ratio_to_peer": kin.pop("kinematic_batch_ratio_to_peer"),
        "study_scaling_2_workers": study.pop("study_scaling_2_workers"),
        "study_overhead_ratio": study.pop("study_overhead_ratio"),
        **gov,
        **creep_cost,
        "batched_closed_loop_ratio_to_raw": batched.pop("batched_closed_loop_ratio_to_raw"),
        "batch_thread_scaling": batched.pop("batch_thread_scaling"),
        "batched_closed_loop_ratio_to_mujoco_rollout": batched.pop(
            "batched_closed_loop_ratio_to_mujoco_rollout"
        ),
        "mujoco_rollout_thread_scaling": batched.pop("mujoco_rollout_thread_scaling"),
    }
    assert set(ratios) == set(RATIO_KEYS), set(ratios) ^ set(RATIO_KEYS)
    results = {
        **ratios,
        "realtime_factor_7_1_mujoco": mj.pop("realtime_factor_7_1_mujoco"),
        "realtime_factor_raw_mj_step": raw * mj["physics_timestep_s"],
        **mj,
        **batched,
        "closed_loop_breakdown_per_control_step_reference": closed_loop_breakdown(False),
        "closed_loop_breakdown_per_control_step_compiled": closed_loop_breakdown(True),
        "closed_loop_breakdown_per_control_step_native": native_breakdown(),
        **kin,
        **issue27,
        **mcap_encodings(),
        **study,
        "repeats": REPEATS,
        "goals": {
            "closed_loop_ratio_to_raw": "<= 1.5",
            "batched_closed_loop_ratio_to_raw": "<= 1.2",
            "batch_thread_scaling": ">= 1.8",
            "recording_overhead_ratio": "<= 1.1",
            "kinematic_batch_ratio_to_peer": ">= 100",
            "study_scaling_2_workers": ">= 1.8",
            "study_overhead_ratio": "<= 1.1",
            "native_coverage": "1.0 (the governor's exact solves aside)",
            "closed_loop_ratio_to_raw_by_scenario": "each <= 1.3 (governed 7.2: <= 1.5); raw:"
            " MuJoCo's calls on the run's own trajectory from compiled code (median),"
            " from Python (from_python), at rest from the start (at_rest)",
            "peak_rss_mib_recorded_10s": "<= 300",
            "study_10k_projected_h": "<= 2.0",
        },
        "machine": platform.machine(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
    }
    width = max(len(k) for k in results)
    for k, v in results.items():
        if k in RATIO_KEYS and isinstance(v, dict):
            spread = f"({v['min']:.3g}-{v['max']:.3g}, n = {v['n']})"
            print(f"{k.ljust(width)}  {v['median']:12.4g}  {spread}")
        elif isinstance(v, float):
            print(f"{k.ljust(width)}  {v:12.4g}")
        elif k == "closed_loop_ratio_to_raw_by_scenario":
            for name, st in v.items():
                path = "native" if st["native"] else "per step"
                spread = f"({st['min']:.3g}-{st['max']:.3g}, n = {st['n']}, {path})"
                beside = "".join(
                    f", {raw} {st[raw]['median']:.3g}"
                    for raw in ("from_python", "at_rest")
                    if isinstance(st.get(raw), dict)
                )
                print(f"  {name.ljust(width - 2)}  {st['median']:12.4g}  {spread}{beside}")
        elif isinstance(v, dict) and k.startswith("closed_loop_breakdown"):
            for kk, vv in v.items():
                print(f"  {kk.ljust(width - 2)}  {vv:12.4g}")
        elif not isinstance(v, dict):
            print(f"{k.ljust(width)}  {v}")
    out_path.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
