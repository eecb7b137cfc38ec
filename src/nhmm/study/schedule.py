"""The order and the batches a study's runs go out to the workers in: the longest first,
then tasks that shrink to one run, so the workers finish together (:func:`batch_sizes`).
"""

from __future__ import annotations

from typing import Any

AUTO_BATCH_MAX = 8
"""The largest batch :func:`batch_sizes` gives: a Ctrl-C drops at most this many runs under
way per worker, and a batch's rows reach the table together."""


def batch_sizes(runs: int, workers: int, batch: int | None = None) -> list[int]:
    """The sizes of the tasks ``runs`` runs go out in, in order, on ``workers`` workers.

    ``batch`` given: tasks of ``batch`` runs (the last the rest). None: guided
    self-scheduling: each task takes a ``1 / (2 workers)`` share of the runs still to hand
    out, at most :data:`AUTO_BATCH_MAX`, so the big tasks go first and the last ones are
    one run each: the workers finish within about one run of each other (tasks of one
    fixed size leave all but one worker idle for up to a whole task at the end).
    """
    if batch is not None:
        return [min(batch, runs - i) for i in range(0, runs, batch)]
    sizes, left = [], runs
    while left > 0:
        size = min(AUTO_BATCH_MAX, max(1, -(-left // (2 * max(1, workers)))))
        sizes.append(size)
        left -= size
    return sizes


def longest_first(jobs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Jobs (:func:`nhmm.study.jobs.jobs_of`) in the order the workers take them: the
    longest simulated duration first (the longest-processing-time rule: the short ones fill
    the workers' ends), ties in plan order. The rows do not depend on the order (each run's
    row is its own).
    """
    return sorted(jobs, key=lambda j: -float(j["scenario"]["duration"]))
