"""Many runs on the mujoco plant at once: B robots stepped together by the native path.

:func:`simulate_batch` runs scenarios (each its own start, gains, model scales, law's
numbers, duration) and returns one :class:`~nhmm.result.RunResult` per scenario, equal
to what :func:`nhmm.run.simulate` returns for it, bit for bit (``tests/test_batch.py``).

The robots whose control step is one compiled call (the exact linearization, a compiled
law on both parts, exact sensing, no governor; :meth:`.Plant.why_not_native`)
run together (:class:`nhmm.native_run.NativeRun`): one compiled call per thread runs its
share of the robots, each for its whole duration, control steps, laws and logged
instants included; the calls release the GIL, so ``threads`` threads run at once. The
other runs (a law in Python, a governed run, noisy encoders) are the batch's reference:
they run one after the other with :func:`~nhmm.run.simulate`.

What it does not do: record (a study records its worst runs afterwards), show progress,
or stop on Ctrl-C mid-batch (an interrupted batch raises).
"""

from __future__ import annotations

import time
from typing import Any

from nhmm.controllers import build_controller
from nhmm.errors import NhmmError
from nhmm.native_run import PLANT, NativeRun, Robot
from nhmm.plants import make_plant
from nhmm.plants.mujoco.native.group import NativeGroup
from nhmm.result import RunResult
from nhmm.run import simulate
from nhmm.run_plan import check_plant_step, plan_steps, start
from nhmm.scenario import Scenario


def simulate_batch(
    scenarios: list[Scenario],
    *,
    duration: float | None = None,
    threads: int = 1,
    labels: list[str] | None = None,
) -> list[RunResult]:
    """Run every scenario on the mujoco plant; the results in the scenarios' order.

    A batched robot's ``wall_s`` is an equal share of its group's stepping wall time (one
    compiled call runs the group); a run of the reference path has its own.

    Args:
        scenarios: The runs (validated scenarios; their ``plant`` key is ignored).
        duration: Simulated time [s] of every run, overriding the files'.
        threads: Threads that run the batched robots (each a share of them).
        labels: One per scenario (e.g. a study's law): robots of different labels never
            share a group, so each label's ``wall_s`` sums to its own runs' stepping time,
            not a share of another's. None: one label for all.

    Raises:
        NhmmError: A scenario cannot start (as :func:`~nhmm.run.simulate` raises).
    """
    if not (isinstance(threads, int) and threads >= 1):
        raise NhmmError(f"threads = {threads!r}: must be a whole number >= 1")
    if labels is not None and len(labels) != len(scenarios):
        raise NhmmError(f"labels: {len(labels)} given for {len(scenarios)} scenarios")
    out: list[RunResult | None] = [None] * len(scenarios)
    robots: list[tuple[int, Robot]] = []
    for i, sc in enumerate(scenarios):
        ctrl = build_controller(sc, PLANT)
        plant = None
        if ctrl.compiled_laws() is not None:  # else a law in Python: no plant built for it here
            dt, log_every, steps, n_log = plan_steps(sc, ctrl, PLANT, duration)
            plant = make_plant(PLANT, sc)
            check_plant_step(plant, dt, sc)
            start(sc, PLANT, ctrl, plant, dt)
        if plant is not None and plant.why_not_native(ctrl) is None:
            robots.append((i, Robot(sc, ctrl, plant, dt, log_every, steps, n_log)))
        else:  # the batch's reference: one by one
            out[i] = simulate(sc, plant=PLANT, duration=duration, progress=False)
    for group in _groups(robots, labels or [""] * len(scenarios)):
        run = NativeRun([r for _, r in group])
        wall0 = time.perf_counter()
        run.advance(threads=threads)
        results = run.results((time.perf_counter() - wall0) / len(group))
        for (i, _), res in zip(group, results, strict=True):
            out[i] = res
    return [r for r in out if r is not None]


def _groups(robots: list[tuple[int, Robot]], labels: list[str]) -> list[list[tuple[int, Robot]]]:
    """Robots that can share a table (one model structure, control step and log step) and
    share a label.
    """
    groups: dict[tuple[Any, ...], list[tuple[int, Robot]]] = {}
    for i, r in robots:
        key = (*NativeGroup.key(r.plant, r.dt), r.log_every, labels[i])
        groups.setdefault(key, []).append((i, r))
    return list(groups.values())
