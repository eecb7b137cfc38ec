"""Raw MuJoCo on a closed loop's own trajectory, and where a native closed loop's time goes.

A scenario's closed loop moves the robot; the raw ``mj_step`` loop from its start state
leaves it at rest (ctrl = 0). MuJoCo's cost depends on the state: this model's NoSlip
solver (``noslip_iterations`` 100, ``noslip_tolerance`` 1e-15) converges in about 17
sweeps at rest and runs to its cap of 100 in a quarter to a third of the steps of the
7.1 arm under Astolfi. :func:`record` takes a closed loop's state and ``ctrl`` at each
control step of a window (and the rolling compensator's memory at its start);
:func:`replay` runs the window again with MuJoCo's own calls, ``mj_step1`` and
``mj_step2``, from each recorded state with its ``ctrl``, the plant's J̇q̇ compensation
between them as the closed loop has it, and times only the two MuJoCo calls: the same
physics on the same trajectory, bit for bit (``tests/test_physics_in_motion.py``),
without nhmm's control, slip meter, checks and logging. That is the raw cost a closed
loop is measured against (``scale.closed_loop_ratio``).

``python benchmarks/physics_in_motion.py SCENARIO [REPEATS]`` prints, per physics step,
for interleaved repeats: the raw loop at rest, the replay, and the closed loop (native),
with the time inside MuJoCo's own pipeline (its ``mjData.timer`` sums, fed a cycle
counter through ``mjcb_time``) and the NoSlip sweeps (mean, share at the cap).
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
PIPELINE = ("POSITION", "VELOCITY", "ACTUATION", "CONSTRAINT", "ADVANCE")
"""MuJoCo's stage timers (``mjtTimer``) that together make up ``mj_step1`` + ``mj_step2``."""


COMPENSATOR = ("state_i", "prev_key", "prevJ")
"""The rolling compensator's memory between physics steps (``StepKernels`` arrays)."""


@dataclass
class Trajectory:
    """A closed loop's window: the plant, and per control step its state and ``ctrl``."""

    plant: Any
    states: np.ndarray
    """(steps + 1, mj_stateSize(mjSTATE_INTEGRATION)): the state at each control step's
    start, and at the window's end."""
    ctrls: np.ndarray
    """(steps, nu): the ``ctrl`` the closed loop set in that control step."""
    substeps: int
    """Physics steps per control step."""
    memory: tuple[np.ndarray, ...]
    """The compensator's memory (:data:`COMPENSATOR`) at the window's start."""


def started_run(sc: Any, until: float) -> tuple[Any, Any, Any, float, int]:
    """A scenario's controller, mujoco plant and run log as :func:`nhmm.run.simulate` sets
    them up for ``until`` simulated seconds, after the start's logged row; the control
    step [s] and the run's control steps."""
    from nhmm.controllers import build_controller
    from nhmm.plants import make_plant
    from nhmm.run_log import RunLogger
    from nhmm.run_plan import check_plant_step, plan_steps, start

    ctrl = build_controller(sc, "mujoco")
    dt, log_every, steps, n_log = plan_steps(sc, ctrl, "mujoco", until)
    plant = make_plant("mujoco", sc)
    check_plant_step(plant, dt, sc)
    start(sc, "mujoco", ctrl, plant, dt)
    log = RunLogger(plant, ctrl, n_log, log_every, sc.arm is not None, None, False)
    plant.run_steps(ctrl, dt, 0, log)
    return ctrl, plant, log, dt, steps


def run_to(plant: Any, ctrl: Any, log: Any, dt: float, k: int, each: int = 250) -> None:
    """Run the closed loop on to control step k, ``each`` control steps a call."""
    while log.k < k:
        plant.run_steps(ctrl, dt, min(each, k - log.k), log)


def record(sc: Any, t1: float, t2: float) -> Trajectory:
    """The closed loop's states and ``ctrl`` of its control steps in [t1, t2) [s] (run a
    control step a call from t1: the native loop stops and resumes bit for bit)."""
    ctrl, plant, log, dt, steps = started_run(sc, t2)
    run_to(plant, ctrl, log, dt, round(t1 / dt))
    m, d = plant.model, plant.data
    memory = tuple(getattr(plant.step_kernels, a).copy() for a in COMPENSATOR)
    states = np.zeros((steps - log.k + 1, mujoco.mj_stateSize(m, SPEC)))
    ctrls = np.zeros((steps - log.k, m.nu))
    for i in range(len(ctrls)):
        mujoco.mj_getState(m, d, states[i], SPEC)
        run_to(plant, ctrl, log, dt, log.k + 1)
        ctrls[i] = d.ctrl
    mujoco.mj_getState(m, d, states[-1], SPEC)
    return Trajectory(plant, states, ctrls, plant.substeps(dt), memory)


def replay(tr: Trajectory, check: bool = False) -> float:
    """Wall time [s] of MuJoCo's ``mj_step1`` and ``mj_step2`` over the trajectory's
    physics steps: each control step from its recorded state (the state's reset untimed)
    with its ``ctrl``, the plant's rolling compensation between the two calls (untimed)
    as in the closed loop. ``check``: raise unless each control step ends at the next
    recorded state, bit for bit.
    """
    plant = tr.plant
    m, d, fast = plant.model, plant.data, plant.step_kernels
    for name, saved in zip(COMPENSATOR, tr.memory, strict=True):
        getattr(fast, name)[...] = saved
    step1, step2, clock = mujoco.mj_step1, mujoco.mj_step2, time.perf_counter
    end = np.zeros(tr.states.shape[1])
    total = 0.0
    for i, c in enumerate(tr.ctrls):
        mujoco.mj_setState(m, d, tr.states[i], SPEC)
        d.ctrl[:] = c
        for _ in range(tr.substeps):
            t0 = clock()
            step1(m, d)
            t1 = clock()
            if plant.compensate:
                fast.compensate(d)
            t2 = clock()
            step2(m, d)
            total += clock() - t2 + t1 - t0
        if check:
            mujoco.mj_getState(m, d, end, SPEC)
            if not np.array_equal(end, tr.states[i + 1]):
                raise AssertionError(f"the replay left the trajectory in control step {i}")
    return total


def replay_native(tr: Trajectory, cpu: bool = False) -> float:
    """Time [s] inside ``mj_step1`` and ``mj_step2`` over the trajectory's physics steps,
    called from compiled code as the native loop calls them (no Python between steps),
    from the window's first state with each control step's ``ctrl`` and the plant's rolling
    compensation between the calls (untimed): the closed loop's physics, without nhmm's
    control, slip meter, checks and logging (:func:`_replay_kernel`; its last state is
    checked to be the closed loop's, bit for bit). Wall time on the cycle counter; with
    ``cpu``, the replay's thread CPU time times the share of its cycles inside the two calls
    (for a loaded machine, where wall time counts the time the thread waits).

    Raises:
        AssertionError: The replay left the trajectory (it needs a plant that ran natively).
    """
    plant = tr.plant
    m, d, fast = plant.model, plant.data, plant.step_kernels
    native = plant.native_run[1].native
    for name, saved in zip(COMPENSATOR, tr.memory, strict=True):
        getattr(fast, name)[...] = saved
    mujoco.mj_setState(m, d, tr.states[0], SPEC)
    kernel, tps = _replay_kernel()
    cpu0 = time.thread_time()
    ticks, total = kernel(native.layout, native.robots, native.sizes, tr.ctrls, tr.substeps)
    cpu_s = time.thread_time() - cpu0
    end = np.zeros(tr.states.shape[1])
    mujoco.mj_getState(m, d, end, SPEC)
    if not np.array_equal(end, tr.states[-1]):
        raise AssertionError("the compiled replay left the closed loop's trajectory")
    return cpu_s * ticks / total if cpu else ticks / tps


_KERNEL: list[Any] = []


def _replay_kernel() -> tuple[Any, float]:
    """The compiled replay (built once) and the cycle counter's ticks per second."""
    if _KERNEL:
        return _KERNEL[0], _KERNEL[1]
    import numba

    from nhmm.plants.mujoco.native.kernels import _compensate
    from nhmm.plants.mujoco.native.memory import _call2, _field

    cycles = _cycles()

    @numba.njit(nogil=True, error_model="numpy")
    def kernel(layout, robots, sizes, ctrls, k):  # pragma: no cover - compiled
        o, nd, r = layout[0], sizes[0], robots[0]
        m, d, cap = r.m, r.d, nd.cap
        geom, adr = np.empty((cap, 2), dtype=np.int32), np.empty(cap, dtype=np.int32)
        dim, frame, friction = np.empty(cap, dtype=np.int32), np.empty((cap, 9)), np.empty((cap, 1))
        ticks, start = 0, cycles()
        for i in range(ctrls.shape[0]):
            ctrl = _field(d, o.ctrl, nd.nu)
            for j in range(nd.nu):
                ctrl[j] = ctrls[i, j]
            for _ in range(k):
                t0 = cycles()
                _call2(o.mj_step1, m, d)
                ticks += cycles() - t0
                if r.compensate:
                    _compensate(d, o, r, nd, geom, adr, dim, frame, friction)
                t0 = cycles()
                _call2(o.mj_step2, m, d)
                ticks += cycles() - t0
        return ticks, cycles() - start

    _KERNEL[:] = [kernel, _ticks_per_s(cycles)]
    return _KERNEL[0], _KERNEL[1]


def at_rest(plant: Any, s0: np.ndarray, n: int) -> float:
    """Wall time [s] of n raw ``mj_step`` from state ``s0`` (``ctrl`` as in ``s0``)."""
    m, d = plant.model, plant.data
    mujoco.mj_setState(m, d, s0, SPEC)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0


def noslip_sweeps(d: Any) -> int:
    """The NoSlip solver's sweeps in the last step: its statistics follow the main
    solver's in ``mjData.solver`` and, unlike Newton's, evaluate no line search."""
    n = int(d.solver_niter[0])
    return int(np.count_nonzero(d.solver.neval[:n] == 0))


# ---- the decomposition (main): MuJoCo's own stage timers on a cycle counter ----


def _cycles() -> Any:
    """A compiled function that reads the CPU's cycle counter (``llvm.readcyclecounter``)."""
    import numba
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic

    @intrinsic
    def read(typingctx):
        def codegen(context, builder, sig, args):
            fnty = ir.FunctionType(ir.IntType(64), [])
            fn = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=fnty)
            return builder.call(fn, [])

        return types.int64(), codegen

    @numba.njit(nogil=True)
    def cycles():  # pragma: no cover - compiled
        return read()

    return cycles


def _ticks_per_s(cycles: Any) -> float:
    """The cycle counter's ticks per second (against ``perf_counter`` over 0.2 s)."""
    a, t0 = cycles(), time.perf_counter()
    time.sleep(0.2)
    b, t1 = cycles(), time.perf_counter()
    if b <= a:
        raise RuntimeError("no cycle counter on this CPU (llvm.readcyclecounter reads 0)")
    return (b - a) / (t1 - t0)


def _cycle_clock() -> tuple[Any, float]:
    """A ``mjcb_time`` callback that reads the cycle counter (a numba cfunc: no Python, no
    GIL, inside the native loop too) and its ticks per second."""
    import numba
    from numba import types

    cycles = _cycles()

    @numba.cfunc(types.float64())
    def clock():  # pragma: no cover - compiled
        return float(cycles())

    return clock, _ticks_per_s(cycles)


def _reset_timers(d: Any) -> None:
    for i in range(int(mujoco.mjtTimer.mjNTIMER)):
        d.timer[i].duration, d.timer[i].number = 0.0, 0


def _pipeline_s(d: Any, tps: float) -> dict[str, float]:
    return {k: d.timer[getattr(mujoco.mjtTimer, "mjTIMER_" + k)].duration / tps for k in PIPELINE}


def decompose(path: Path, seconds: float = 2.0, repeats: int = 3) -> dict[str, Any]:
    """Per physics step [µs], interleaved: raw at rest (the start state, D = ``seconds``),
    the replay of the closed loop's window [D, 2D] from compiled code (``replay_native``:
    ``wall_us`` is the time inside MuJoCo's two calls) and from Python (``replay``), and
    the closed loop over that window; each with MuJoCo's pipeline time (its stage timers),
    and the NoSlip sweeps. The ratios: closed over the compiled replay, over at rest, and
    the compiled replay over at rest."""
    from nhmm.scenario import load_scenario

    sc = load_scenario(path)
    clock, tps = _cycle_clock()
    tr = record(sc, seconds, 2 * seconds)
    m, d = tr.plant.model, tr.plant.data
    n = len(tr.ctrls) * tr.substeps
    s0 = np.zeros(mujoco.mj_stateSize(m, SPEC))
    rest_plant = started_run(sc, seconds)[1]  # the raw loop's start (scale.py's)
    mujoco.mj_getState(rest_plant.model, rest_plant.data, s0, SPEC)
    mujoco.set_mjcb_time(clock.ctypes)
    rows: dict[str, list[dict[str, float]]] = {
        "at_rest": [],
        "replay": [],
        "replay_native": [],
        "closed": [],
    }
    try:
        for _ in range(repeats):
            _reset_timers(d)
            wall = replay_native(tr)
            rows["replay_native"].append(_row(wall, _pipeline_s(d, tps), n))
            _reset_timers(rest_plant.data)
            wall = at_rest(rest_plant, s0, n)
            rows["at_rest"].append(_row(wall, _pipeline_s(rest_plant.data, tps), n))
            _reset_timers(d)
            wall = replay(tr)
            rows["replay"].append(_row(wall, _pipeline_s(d, tps), n))
            ctrl, plant, log, dt, steps = started_run(sc, 2 * seconds)
            run_to(plant, ctrl, log, dt, round(seconds / dt))
            _reset_timers(plant.data)
            t0 = time.perf_counter()
            run_to(plant, ctrl, log, dt, steps)
            wall = time.perf_counter() - t0
            rows["closed"].append(_row(wall, _pipeline_s(plant.data, tps), n))
    finally:
        mujoco.set_mjcb_time(None)
    out: dict[str, Any] = {
        k: {f: statistics.median(r[f] for r in v) for f in v[0]} for k, v in rows.items()
    }
    out["noslip_at_rest"] = _sweeps(rest_plant, s0, n, None)
    out["noslip_replay"] = _sweeps(tr.plant, tr.states, n, tr)
    out["closed_over_replay"] = out["closed"]["wall_us"] / out["replay_native"]["wall_us"]
    out["closed_over_at_rest"] = out["closed"]["wall_us"] / out["at_rest"]["wall_us"]
    out["replay_over_at_rest"] = out["replay_native"]["wall_us"] / out["at_rest"]["wall_us"]
    return out


def _row(wall: float, pipe: dict[str, float], n: int) -> dict[str, float]:
    row = {"wall_us": wall / n * 1e6, "mujoco_pipeline_us": sum(pipe.values()) / n * 1e6}
    row["outside_pipeline_us"] = row["wall_us"] - row["mujoco_pipeline_us"]
    row.update({k.lower() + "_us": v / n * 1e6 for k, v in pipe.items()})
    return row


def _sweeps(plant: Any, states: np.ndarray, n: int, tr: Trajectory | None) -> dict[str, float]:
    """NoSlip sweeps per physics step over n raw steps from ``states`` (one state: at rest)
    or over the replay of ``tr``: mean, median, share at the cap."""
    m, d = plant.model, plant.data
    got = []
    if tr is None:
        mujoco.mj_setState(m, d, states, SPEC)
        for _ in range(n):
            mujoco.mj_step(m, d)
            got.append(noslip_sweeps(d))
    else:
        fast = plant.step_kernels
        for name, saved in zip(COMPENSATOR, tr.memory, strict=True):
            getattr(fast, name)[...] = saved
        for i, c in enumerate(tr.ctrls):
            mujoco.mj_setState(m, d, tr.states[i], SPEC)
            d.ctrl[:] = c
            for _ in range(tr.substeps):
                mujoco.mj_step1(m, d)
                if plant.compensate:
                    fast.compensate(d)
                mujoco.mj_step2(m, d)
                got.append(noslip_sweeps(d))
    a = np.array(got)
    cap = m.opt.noslip_iterations
    return {
        "mean": float(a.mean()),
        "median": float(np.median(a)),
        "at_cap": float(np.mean(a >= cap)),
    }


if __name__ == "__main__":
    if not 2 <= len(sys.argv) <= 3:
        sys.exit("usage: benchmarks/physics_in_motion.py SCENARIO.toml [REPEATS]")
    reps = int(sys.argv[2]) if len(sys.argv) == 3 else 3
    print(json.dumps(decompose(Path(sys.argv[1]), 2.0, reps), indent=1))
