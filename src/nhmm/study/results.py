"""A study folder's results: Parquet parts written whole, read back for resume, status and
the table (layout: :mod:`nhmm.study.execute`)."""

from __future__ import annotations

import json
import os
import time
import uuid
from pathlib import Path
from typing import Any


def _union_table(rows: list[dict[str, Any]]) -> Any:
    """A pyarrow Table of rows whose keys differ (plants report different summaries): the
    columns are the union, in first-seen order; a row without one holds null there.
    (``Table.from_pylist`` alone takes the first row's keys and drops the rest.)"""
    import pyarrow as pa

    columns: dict[str, None] = {}
    for r in rows:
        columns.update(dict.fromkeys(r))
    return pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows])


class Results:
    """The results folder: parts written whole, read back for resume and the table."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.dir = out / "results"
        self.dir.mkdir(parents=True, exist_ok=True)

    def parts(self) -> list[Path]:
        return sorted(self.dir.glob("part-*.parquet"))

    def rows(self) -> list[dict[str, Any]]:
        import pyarrow.parquet as pq

        rows: list[dict[str, Any]] = []
        for p in self.parts():
            rows.extend(pq.read_table(p).to_pylist())
        return rows

    def done(self) -> set[str]:
        import pyarrow.parquet as pq

        ids: set[str] = set()
        for p in self.parts():
            ids.update(pq.read_table(p, columns=["run_id"]).column("run_id").to_pylist())
        return ids

    def append(self, rows: list[dict[str, Any]]) -> None:
        """Write rows as one new part: to a temporary name, fsynced, then renamed."""
        if not rows:
            return
        import pyarrow.parquet as pq

        name = f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.dir / f".{name}.tmp"
        pq.write_table(_union_table(rows), tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, self.dir / name)

    def table(self) -> Any:
        """All rows in run order, one pyarrow Table (columns: the union over the rows)."""
        import pyarrow as pa

        rows = sorted(self.rows(), key=lambda r: r["index"])
        return _union_table(rows) if rows else pa.table({})

    def consolidate(self) -> Path:
        import pyarrow.parquet as pq

        path = self.out / "results.parquet"
        tmp = self.out / ".results.parquet.tmp"
        pq.write_table(self.table(), tmp)
        os.replace(tmp, path)
        return path


def read_plan(out: Path) -> dict[str, Any]:
    """plan.json of a study folder (what ``status`` and ``report`` need, no study file)."""
    from nhmm.errors import NhmmError

    path = out / "plan.json"
    if not path.is_file():
        raise NhmmError(f"{out}: not a study folder (no plan.json); run `nhmm study run` first")
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def status(out: Path) -> dict[str, Any]:
    """Counts per law × plant: planned, finished, failed."""
    plan = read_plan(out)
    rows = Results(out).rows()
    cells: dict[str, dict[str, int]] = {}
    for r in plan["runs"]:
        c = cells.setdefault(f"{r['law']}/{r['plant']}", {"planned": 0, "finished": 0, "failed": 0})
        c["planned"] += 1
    for row in rows:
        c = cells[f"{row['law']}/{row['plant']}"]
        c["finished"] += 1
        c["failed"] += bool(row["failed"])
    return {
        "study": plan["name"],
        "planned": len(plan["runs"]),
        "finished": len(rows),
        "failed": sum(bool(r["failed"]) for r in rows),
        "cells": cells,
    }
