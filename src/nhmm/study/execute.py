"""Running a study: a local process pool by default, a Dask cluster on request; results
appended to Parquet as runs finish, resumable after a kill.

Layout of a study folder (``--out``)::

    study.toml            the study file, as run
    plan.json             every run: index, id, sample, law, plant, parameters
    results/part-*.parquet  finished runs, one file per flush, every 32 merged into one
                          (written to a temporary name, then renamed: a part on disk is
                          always whole; :mod:`nhmm.study.results`)
    results.parquet       all rows in run order (rewritten when a run of the study ends)
    recordings/<run_id>/  the worst runs by ``rank_by``, if ``record_worst`` asks

Ctrl-C (SIGINT, to the process or its group) stops the study at once: the workers are ended (a
run under way is dropped, to be run on resume), the finished rows are written, results.parquet
is rewritten whole, and :class:`StudyInterrupted` says how many of the asked runs are saved
(``nhmm study run`` prints it and exits 130).

Resuming (``nhmm study run`` again on the same folder) reads the parts, skips the runs they
hold and runs the rest: a row is never lost (a part is renamed into place whole) nor duplicated
(a finished run id is never run again). A run that fails (diverged, left its chart, a refused
parameter) is a row with its status and message; the study goes on.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import shutil
import signal
import time
from collections.abc import Generator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from nhmm.errors import NhmmError
from nhmm.study.jobs import jobs_of, run_batch_jobs, run_job
from nhmm.study.results import Results
from nhmm.study.schedule import batch_sizes, longest_first
from nhmm.study.spec import Run, StudyPlan

WALL_COLUMNS = ("wall_s", "summary.wall_s")
"""Wall-clock columns: the only ones that differ between two runs of a study."""
FLUSH_S = 2.0
"""Finished rows are written out at least this often [s of wall time]."""


class StudyInterrupted(NhmmError):
    """Ctrl-C stopped a study; its finished runs are saved (``saved`` of ``asked``)."""

    def __init__(self, out: Path, saved: int, asked: int) -> None:
        self.out, self.saved, self.asked = out, saved, asked
        super().__init__(
            f"{out}: interrupted; {saved} of {asked} runs saved; run the same command to resume"
        )


def _interrupted_row(row: dict[str, Any]) -> bool:
    """A row of a run that Ctrl-C cut short (its worker got the signal too): not a result."""
    return str(row.get("status", "")).startswith("interrupted")


def _ignore_sigint() -> None:
    """Pool workers leave Ctrl-C to the parent, which ends them (a group's SIGINT would
    otherwise cut their runs short into rows that are not results).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def prepare(plan: StudyPlan, out: Path) -> None:
    """Write study.toml and plan.json into a new study folder; refuse a folder of another
    study (a different plan) so a resume never mixes two.
    """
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
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: Any = None,
    limit: int | None = None,
    progress: bool = True,
    batch: int | None = None,
) -> dict[str, Any]:
    """Run the study's unfinished runs (the first ``limit`` of the plan if given) and
    return counts. ``scheduler``: a Dask scheduler address (``tcp://…``) or an existing
    ``distributed.Client``; default a local process pool of ``workers`` processes.
    ``batch``: runs each local worker (or Dask task) takes at once, as one batch of robots
    (:func:`run_batch_jobs`; 1: one run at a time; None: shrinking batches,
    :func:`batch_sizes`). The runs go out longest first (:func:`longest_first`).
    """
    out = Path(out)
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
    n_workers = workers or os.cpu_count() or 1
    sizes = batch_sizes(len(todo), n_workers, batch)
    rows = _engine(plan, todo, workers, scheduler, sizes)
    try:
        for row in rows:
            if _interrupted_row(row):  # Ctrl-C reached the run before it reached us
                raise KeyboardInterrupt
            pending.append(row)
            failed += bool(row["failed"])
            if bar is not None:
                bar.update(1)
            if time.monotonic() - last >= FLUSH_S:
                results.append(pending)
                pending, last = [], time.monotonic()
    except KeyboardInterrupt:
        with _sigint_ignored():  # a second Ctrl-C must not cut the saving short
            rows.close()  # ends the workers
            results.append(pending)
            pending = []
            if bar is not None:
                bar.close()
            results.consolidate()
            saved = len(results.done() & {r.run_id for r in wanted})
        raise StudyInterrupted(out, saved, len(wanted)) from None
    finally:
        rows.close()
        results.append(pending)  # an error: keep what finished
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


class _sigint_ignored:
    """A block that SIGINT does not interrupt (the main thread's handler is restored)."""

    def __enter__(self) -> None:
        self.old = signal.signal(signal.SIGINT, signal.SIG_IGN)

    def __exit__(self, *exc: object) -> None:
        signal.signal(signal.SIGINT, self.old)


def _engine(
    plan: StudyPlan, todo: list[Run], workers: int | None, scheduler: Any, sizes: list[int]
) -> Generator[dict[str, Any], None, None]:
    """Rows as runs (or batches of them, ``sizes`` runs each in turn: :func:`batch_sizes`)
    finish: on a Dask cluster, or in a local process pool.
    """
    if not todo:
        return
    jobs = longest_first(list(jobs_of(plan, todo)))
    if max(sizes) > 1:
        ends = list(itertools.accumulate(sizes))
        tasks: list[Any] = [jobs[e - n : e] for n, e in zip(sizes, ends, strict=True)]
        fn: Any = run_batch_jobs
    else:
        tasks, fn = jobs, run_job
    if scheduler is not None:
        from distributed import Client
        from distributed import as_completed as dask_completed

        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        dask_futures = []
        try:
            dask_futures = client.map(fn, tasks, pure=False)
            for dfut in dask_completed(dask_futures):
                yield from _rows(dfut.result())
        finally:
            client.cancel([f for f in dask_futures if not f.done()])
            if client is not scheduler:
                client.close()
        return
    n = workers or os.cpu_count() or 1
    if n == 1:
        for task in tasks:
            yield from _rows(fn(task))
        return
    pool = ProcessPoolExecutor(max_workers=n, initializer=_ignore_sigint)
    futures = [pool.submit(fn, task) for task in tasks]
    try:
        for fut in as_completed(futures):
            yield from _rows(fut.result())
    except BaseException:  # Ctrl-C or an error: end the workers now, not after their runs
        _stop_pool(pool)
        raise
    pool.shutdown(wait=True)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the worker processes (their runs under way are
    lost; a resume runs them again).
    """
    processes = list((pool._processes or {}).values())  # no public handle on the workers
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=1.0)
        if p.is_alive():
            p.kill()


def _rows(out: dict[str, Any] | list[dict[str, Any]]) -> list[dict[str, Any]]:
    return out if isinstance(out, list) else [out]


def worst_runs(plan: StudyPlan, rows: list[dict[str, Any]], n: int) -> list[dict[str, Any]]:
    """The n completed rows with the largest ``rank_by`` (failed runs have no value)."""
    key = f"summary.{plan.study.rank_by}"
    ranked = [r for r in rows if not r["failed"] and isinstance(r.get(key), int | float)]
    return sorted(ranked, key=lambda r: (-float(r[key]), r["index"]))[:n]


def record_worst(plan: StudyPlan, out: str | os.PathLike[str]) -> list[Path]:
    """Re-run the ``record_worst`` worst runs with recordings, into recordings/<run_id>/
    (a run folder with its summary.json already there is kept).
    """
    from nhmm.outputs import run_to_folder

    out = Path(out)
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
