"""A study folder's results: Parquet parts written whole, read back for resume, status and
the table (layout: :mod:`nhmm.study.execute`).

A study flushes its finished rows every 2 s, and with runs of many seconds a flush holds
one or two rows: a 10,000-run study would leave thousands of small parts, each a file
that a resume (:meth:`Results.done`) and the final table open. Every :data:`COMPACT_AT`
parts that one process has written are merged into one part (written whole like any
other, then the merged ones removed). A kill between the two leaves a row in two parts;
reading keeps the first (a run id is one run, its rows copies of each other).
"""

from __future__ import annotations

import json
import os
import time
import uuid
from pathlib import Path
from typing import Any


def _union_table(rows: list[dict[str, Any]]) -> Any:
    """A pyarrow Table of rows whose keys differ (plants report different summaries).

    The columns are the union, in first-seen order; a row without one holds null there
    (``Table.from_pylist`` alone takes the first row's keys and drops the rest).
    """
    import pyarrow as pa

    columns: dict[str, None] = {}
    for r in rows:
        columns.update(dict.fromkeys(r))
    return pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows])


COMPACT_AT = 32
"""Small parts a process writes before it merges them into one (module doc)."""


class Results:
    """The results folder: parts written whole, read back for resume and the table."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.dir = out / "results"
        self.dir.mkdir(parents=True, exist_ok=True)
        self._small: list[Path] = []
        """Parts this process wrote since its last merge (:meth:`compact`)."""

    def parts(self) -> list[Path]:
        """The part files, oldest first."""
        return sorted(self.dir.glob("part-*.parquet"))

    def rows(self) -> list[dict[str, Any]]:
        """Every finished run's row, once each, in the order the parts were written."""
        import pyarrow.parquet as pq

        rows: list[dict[str, Any]] = []
        seen: set[str] = set()
        for p in self.parts():
            for row in pq.read_table(p).to_pylist():
                if row["run_id"] not in seen:  # a kill mid-merge leaves copies (module doc)
                    seen.add(row["run_id"])
                    rows.append(row)
        return rows

    def done(self) -> set[str]:
        """The run ids of the finished runs."""
        import pyarrow.parquet as pq

        ids: set[str] = set()
        for p in self.parts():
            ids.update(pq.read_table(p, columns=["run_id"]).column("run_id").to_pylist())
        return ids

    def append(self, rows: list[dict[str, Any]]) -> None:
        """Write rows as one new part (:meth:`_write`); every :data:`COMPACT_AT` of them,
        merge them (:meth:`compact`).
        """
        if not rows:
            return
        self._small.append(self._write(rows))
        if len(self._small) >= COMPACT_AT:
            self.compact()

    def compact(self) -> None:
        """Merge the small parts this process wrote into one part, then remove them."""
        import pyarrow.parquet as pq

        small, self._small = self._small, []
        if len(small) < 2:
            return
        rows: list[dict[str, Any]] = []
        for p in small:
            rows.extend(pq.read_table(p).to_pylist())
        self._write(rows)
        for p in small:
            p.unlink()

    def _write(self, rows: list[dict[str, Any]]) -> Path:
        """Rows as one new part: to a temporary name, fsynced, then renamed."""
        import pyarrow.parquet as pq

        name = f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.dir / f".{name}.tmp"
        pq.write_table(_union_table(rows), tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, self.dir / name)
        return self.dir / name

    def table(self) -> Any:
        """All rows in run order, one pyarrow Table (columns: the union over the rows)."""
        import pyarrow as pa

        rows = sorted(self.rows(), key=lambda r: r["index"])
        return _union_table(rows) if rows else pa.table({})

    def consolidate(self) -> Path:
        """Rewrite results.parquet whole from the parts (merging this process's first)."""
        import pyarrow.parquet as pq

        self.compact()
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
