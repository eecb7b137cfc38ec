"""Running a study: a local process pool by default, a Dask cluster on request; results
appended to Parquet as runs finish, resumable after a kill.

Layout of a study folder (``--out``)::

    study.toml            the study file, as run
    plan.json             every run: index, id, sample, law, plant, parameters
    results/part-*.parquet  finished runs, one file per flush (written to a temporary
                          name, then renamed: a part on disk is always whole)
    results.parquet       all rows in run order (rewritten when a run of the study ends)
    recordings/<run_id>/  the worst runs by ``rank_by``, if ``record_worst`` asks

Resuming (``nhmm study run`` again on the same folder) reads the parts, skips the
runs they hold and runs the rest: a row is never lost (a part is renamed into place
whole) nor duplicated (a finished run id is never run again). A run that fails
(diverged, left its chart, a parameter the plant refuses) is a row with its status
and message; the study goes on.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from nhmm.study.results import Results
from nhmm.study.spec import Run, StudyPlan

WALL_COLUMNS = ("wall_s", "summary.wall_s")
"""Wall-clock columns: the only ones that differ between two runs of a study."""
FLUSH_S = 2.0
"""Finished rows are written out at least this often [s of wall time]."""


def flatten(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested dict as one level with dotted names: scalars as they are, lists as JSON
    text (one table cell)."""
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


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """One run, from a self-contained job (scenario as data: a cluster worker needs no
    files): the row of the results table. Never raises for a run's own failure."""
    from nhmm.metrics import summarize
    from nhmm.run import simulate
    from nhmm.scenario import parse_scenario

    row: dict[str, Any] = {
        "index": job["index"],
        "run_id": job["run_id"],
        "sample": job["sample"],
        "law": job["law"],
        "plant": job["plant"],
    }
    row.update({f"param.{k}": _param(v) for k, v in job["params"].items()})
    t0 = time.perf_counter()
    try:
        sc = parse_scenario(job["scenario"], job["run_id"])
        res = simulate(sc, plant=job["plant"], progress=False)
        summary = summarize(res)
        row["status"] = summary["status"]
        row["message"] = ""
        row.update({f"summary.{k}": v for k, v in flatten(summary).items()})
    except Exception as err:  # a run's failure is a row, not the study's end
        row["status"] = f"error: {type(err).__name__}"
        row["message"] = str(err)[:2000]
    row["failed"] = is_failure(row["status"])
    row["wall_s"] = time.perf_counter() - t0
    return row


def _param(v: Any) -> Any:
    """A parameter value for a table cell: numbers as they are, arrays as JSON text."""
    return json.dumps(v) if isinstance(v, list) else v


def jobs_of(plan: StudyPlan, runs: list[Run]) -> Iterator[dict[str, Any]]:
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
        }


def prepare(plan: StudyPlan, out: Path) -> None:
    """Write study.toml and plan.json into a new study folder; refuse a folder of another
    study (a different plan) so a resume never mixes two."""
    out.mkdir(parents=True, exist_ok=True)
    listing = [
        {
            "index": r.index,
            "run_id": r.run_id,
            "sample": r.sample,
            "law": r.law,
            "plant": r.plant,
            "params": r.params,
        }
        for r in plan.runs
    ]
    # what the rows depend on besides their parameters: the study's keys and every law's
    # scenario (a resume with another duration or law must not mix its rows with these)
    inputs = json.dumps(
        [plan.study.model_dump(mode="json")]
        + [plan.scenarios[k].model_dump(mode="json") for k in sorted(plan.scenarios)],
        sort_keys=True,
    )
    head = {
        "name": plan.study.name,
        "rank_by": plan.study.rank_by,
        "vary": sorted(plan.study.vary),
        "inputs_sha256": hashlib.sha256(inputs.encode()).hexdigest(),
    }
    text = json.dumps({**head, "runs": listing}, indent=1) + "\n"
    existing = out / "plan.json"
    if existing.is_file() and existing.read_text() != text:
        from nhmm.errors import NhmmError

        raise NhmmError(
            f"{out}: holds another study's runs (plan.json differs); use a new --out or "
            "remove the folder"
        )
    existing.write_text(text)
    shutil.copyfile(plan.source, out / "study.toml")


def execute(
    plan: StudyPlan,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: Any = None,
    limit: int | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run the study's unfinished runs (the first ``limit`` of the plan if given) and
    return counts. ``scheduler``: a Dask scheduler address (``tcp://…``) or an existing
    ``distributed.Client``; default a local process pool of ``workers`` processes."""
    prepare(plan, out)
    results = Results(out)
    wanted = plan.runs if limit is None else plan.runs[:limit]
    done = results.done()
    todo = [r for r in wanted if r.run_id not in done]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=len(wanted),
            initial=len(wanted) - len(todo),
            unit="run",
            desc=plan.study.name,
            dynamic_ncols=True,
        )
    pending: list[dict[str, Any]] = []
    last = time.monotonic()
    failed = 0
    try:
        for row in _engine(plan, todo, workers, scheduler):
            pending.append(row)
            failed += bool(row["failed"])
            if bar is not None:
                bar.update(1)
            if time.monotonic() - last >= FLUSH_S:
                results.append(pending)
                pending, last = [], time.monotonic()
    finally:
        results.append(pending)
        if bar is not None:
            bar.close()
    results.consolidate()
    return {
        "planned": len(plan.runs),
        "asked": len(wanted),
        "ran": len(todo),
        "skipped": len(wanted) - len(todo),
        "failed": failed,
    }


def _engine(
    plan: StudyPlan, todo: list[Run], workers: int | None, scheduler: Any
) -> Iterator[dict[str, Any]]:
    """Rows as runs finish: on a Dask cluster, or in a local process pool."""
    if not todo:
        return
    if scheduler is not None:
        from distributed import Client
        from distributed import as_completed as dask_completed

        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        try:
            dask_futures = client.map(run_job, list(jobs_of(plan, todo)), pure=False)
            for dfut in dask_completed(dask_futures):
                yield dfut.result()
        finally:
            if client is not scheduler:
                client.close()
        return
    n = workers or os.cpu_count() or 1
    if n == 1:
        for job in jobs_of(plan, todo):
            yield run_job(job)
        return
    with ProcessPoolExecutor(max_workers=n) as pool:
        futures = [pool.submit(run_job, job) for job in jobs_of(plan, todo)]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()


def worst_runs(plan: StudyPlan, rows: list[dict[str, Any]], n: int) -> list[dict[str, Any]]:
    """The n completed rows with the largest ``rank_by`` (failed runs have no value)."""
    key = f"summary.{plan.study.rank_by}"
    ranked = [r for r in rows if not r["failed"] and isinstance(r.get(key), int | float)]
    return sorted(ranked, key=lambda r: (-float(r[key]), r["index"]))[:n]


def record_worst(plan: StudyPlan, out: Path) -> list[Path]:
    """Re-run the ``record_worst`` worst runs with recordings, into recordings/<run_id>/
    (a run folder with its summary.json already there is kept)."""
    from nhmm.outputs import run_to_folder

    n = plan.study.record_worst
    if not n:
        return []
    rows = Results(out).rows()
    by_id = {r.run_id: r for r in plan.runs}
    folders = []
    for row in worst_runs(plan, rows, n):
        run = by_id[row["run_id"]]
        folder = out / "recordings" / run.run_id
        if not (folder / "summary.json").is_file():
            run_to_folder(plan.scenario_of(run), plant=run.plant, out_dir=folder)
        folders.append(folder)
    return folders
