"""A study's runs as self-contained jobs (the scenario as data, so a cluster worker needs
no files), and the results table's row of each: one run (:func:`run_job`) or a batch of
runs stepped together on the mujoco plant (:func:`run_batch_jobs`).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from nhmm.study.law_keys import HOLD_KEY, hold_windows
from nhmm.study.spec import Run, StudyPlan


def flatten(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested dict as one level with dotted names: scalars as they are, lists as JSON
    text (one table cell).
    """
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        elif isinstance(v, list):
            out[key] = json.dumps(v)
        elif isinstance(v, bool | int | float | str) or v is None:
            out[key] = v
    return out


def is_failure(status: str) -> bool:
    """A run that did not complete (a completed run that missed its target is not one)."""
    return not (status == "ok" or status.startswith("target not reached"))


PATH_COLUMNS = {"platform": "path.platform_xy_m", "arm": "path.arm_joint_rad"}
"""The row's path-length column per part (:func:`path_lengths`)."""


def path_lengths(res: Any) -> dict[str, float]:
    r"""The lengths of the run's logged path, per part the scenario has: the platform's
    arc length in the plane, :math:`\sum_k \lVert (x, y)_{k+1} - (x, y)_k \rVert` [m],
    and the arm's in joint space, the same sum over :math:`(\theta_1, \theta_2, \theta_3)`
    [rad] (Euclidean; φ, the base's rolling angle, left out), over the log's samples up
    to the first non-finite one. The polygon through the samples: shorter than the path
    by O(log_dt²) per unit of length where the path is smooth.

    Args:
        res: The run (:class:`nhmm.result.RunResult`).

    Returns:
        :data:`PATH_COLUMNS` name -> length (0 for a log of one sample).
    """
    from nhmm.state import Q

    q = np.asarray(res.q, dtype=float)
    bad = np.nonzero(~np.all(np.isfinite(q), axis=1))[0]
    q = q[: bad[0]] if len(bad) else q
    cols = {"platform": [Q.X, Q.Y], "arm": [Q.THETA1, Q.THETA2, Q.THETA3]}
    out = {}
    for part, col in PATH_COLUMNS.items():
        if getattr(res.scenario, part) is not None:
            steps = np.diff(q[:, cols[part]], axis=0)
            out[col] = float(np.sum(np.linalg.norm(steps, axis=1)))
    return out


def _row(job: dict[str, Any], res: Any, err: Exception | None, wall_s: float) -> dict[str, Any]:
    """The results table's row of a job: its run's summary, or its error."""
    from nhmm.metrics import summarize

    row: dict[str, Any] = {
        "index": job["index"],
        "run_id": job["run_id"],
        "sample": job["sample"],
        "law": job["law"],
        "plant": job["plant"],
    }
    row.update({f"param.{k}": _param(v) for k, v in job["params"].items()})
    if err is None:
        summary = summarize(res)
        if job.get(HOLD_KEY) is not None:  # the window from the run's plan end on
            summary = hold_windows(res, summary, job[HOLD_KEY])
        row["status"] = summary["status"]
        row["message"] = ""
        row.update({f"summary.{k}": v for k, v in flatten(summary).items()})
        row.update(path_lengths(res))
    else:  # a run's failure is a row, not the study's end
        row["status"] = f"error: {type(err).__name__}"
        row["message"] = str(err)[:2000]
    row["failed"] = is_failure(row["status"])
    row["wall_s"] = wall_s
    return row


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """One run, from a self-contained job (scenario as data: a cluster worker needs no
    files): the row of the results table. Never raises for a run's own failure.
    """
    from nhmm.run import simulate
    from nhmm.scenario import parse_scenario

    t0 = time.perf_counter()
    try:
        sc = parse_scenario(job["scenario"], job["run_id"])
        res = simulate(sc, plant=job["plant"], progress=False, **python_laws(job))
    except Exception as err:
        return _row(job, None, err, time.perf_counter() - t0)
    return _row(job, res, None, time.perf_counter() - t0)


def run_batch_jobs(jobs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Jobs on the mujoco plant as one batch (:func:`nhmm.run_batch.simulate_batch`): the
    compiled runs stepped together, the others one by one; the same rows as
    :func:`run_job` would give. A job that cannot start sends the batch back to
    :func:`run_job`, one job at a time (each with its own error).
    """
    from nhmm.run_batch import simulate_batch
    from nhmm.scenario import parse_scenario

    if any(j["plant"] != "mujoco" or j.get("laws") for j in jobs):
        return [run_job(j) for j in jobs]
    t0 = time.perf_counter()
    try:
        scs = [parse_scenario(j["scenario"], j["run_id"]) for j in jobs]
        results = simulate_batch(scs, labels=[j["law"] for j in jobs])  # each law's own wall
    except Exception:
        return [run_job(j) for j in jobs]
    wall = (time.perf_counter() - t0) / len(jobs)
    return [_row(j, r, None, wall) for j, r in zip(jobs, results, strict=True)]


def python_laws(job: dict[str, Any]) -> dict[str, Any]:
    """A job's laws given in Python (``module:name``), imported, for simulate."""
    from nhmm.controllers import law_from_spec

    return {k: law_from_spec(v, f"{job['run_id']}: {k}") for k, v in job.get("laws", {}).items()}


def _param(v: Any) -> Any:
    """A parameter value for a table cell: numbers as they are, arrays as JSON text."""
    return json.dumps(v) if isinstance(v, list) else v


def jobs_of(plan: StudyPlan, runs: list[Run]) -> Iterator[dict[str, Any]]:
    """The picklable job of each run: its ids, law, plant, parameters and scenario."""
    for run in runs:
        sc = plan.scenario_of(run)
        yield {
            "index": run.index,
            "run_id": run.run_id,
            "sample": run.sample,
            "law": run.law,
            "plant": run.plant,
            "params": run.params,
            "scenario": sc.model_dump(mode="json", exclude_none=True),
            "laws": plan.python_laws.get(run.law, {}),
            HOLD_KEY: plan.holds.get(run.law),
        }
