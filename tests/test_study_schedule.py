"""How a study's runs go out to the workers (nhmm.study.schedule) and how a batch of them
is timed per law (nhmm.run_batch labels)."""

import heapq

import numpy as np
import pytest

from nhmm.study.schedule import AUTO_BATCH_MAX, batch_sizes, longest_first


def _finish_times(sizes, workers, cost=lambda task: float(task)):
    """Greedy list scheduling, as a process pool runs a FIFO queue: each task to the worker
    free first; every worker's finish time."""
    free = [0.0] * workers
    for size in sizes:
        heapq.heappush(free, heapq.heappop(free) + cost(size))
    return sorted(free)


@pytest.mark.parametrize("workers", [1, 2, 3, 8])
def test_batches_cover_every_run_once_and_shrink(workers):
    rng = np.random.default_rng(27)
    for runs in [1, 2, 5, 24, 200, *rng.integers(1, 20_000, 20).tolist()]:
        sizes = batch_sizes(runs, workers)
        assert sum(sizes) == runs
        assert all(1 <= s <= AUTO_BATCH_MAX for s in sizes)
        assert sizes == sorted(sizes, reverse=True)  # the big ones first
        # once no more than 2 workers' worth are left, one run a task
        assert sizes[-min(runs, 2 * workers - 1) :] == [1] * min(runs, 2 * workers - 1)


@pytest.mark.parametrize("workers", [2, 3])
def test_equal_runs_finish_within_one_run_of_each_other(workers):
    """Runs of equal cost, dispatched as a pool does (each task to the worker free first,
    simulated exactly): shrinking batches leave the workers' finish times at most one run
    apart (the tail is single runs), where fixed batches of 8 (200 runs: 25 tasks on 2
    workers) leave one worker idle for a whole batch."""
    for runs in (24, 200, 1001):
        free = _finish_times(batch_sizes(runs, workers), workers)
        assert free[-1] - free[0] <= 1.0
    fixed = _finish_times(batch_sizes(200, 2, batch=8), 2)
    assert fixed[-1] - fixed[0] == 8.0


def test_a_given_batch_is_kept():
    assert batch_sizes(10, 2, batch=4) == [4, 4, 2]
    assert batch_sizes(3, 2, batch=1) == [1, 1, 1]


def test_longest_first_keeps_plan_order_among_equals():
    jobs = [{"index": i, "scenario": {"duration": d}} for i, d in enumerate([2, 5, 2, 5, 1])]
    assert [j["index"] for j in longest_first(jobs)] == [1, 3, 0, 2, 4]


def test_labels_keep_each_law_in_its_own_group(compiled_path):
    """Robots of different labels (a study's laws) never share a native group, so each
    group's wall time is its own law's; the results stay each run's own, bit for bit."""
    from nhmm.bundled import bundled_scenarios
    from nhmm.run import simulate
    from nhmm.run_batch import simulate_batch
    from nhmm.scenario import load_scenario
    from test_batch import MUJOCO_S, _same

    by_name = {p.stem: p for p in bundled_scenarios()}
    scs = [load_scenario(by_name[n]) for n in ("paper_7_1_arm_ncs", "smooth_7_1_arm_ncs")] * 2
    labels = ["a", "b", "a", "b"]
    batched = simulate_batch(scs, duration=MUJOCO_S, labels=labels)
    for i, (sc, res) in enumerate(zip(scs, batched, strict=True)):
        _same(res, simulate(sc, plant="mujoco", duration=MUJOCO_S, progress=False), f"{i}")
    # a group's robots share its wall equally: the same figure within a label
    assert batched[0].wall_s == batched[2].wall_s and batched[1].wall_s == batched[3].wall_s
    from nhmm.errors import NhmmError

    with pytest.raises(NhmmError, match="labels: 1 given for 4"):
        simulate_batch(scs, duration=MUJOCO_S, labels=["a"])
