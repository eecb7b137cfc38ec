"""A study's results folder: small parts merged as they accumulate, every row kept once.

A long study flushes a row or two per part; :class:`nhmm.study.results.Results` merges
every ``COMPACT_AT`` of them into one. What must hold: the rows read back, the resume's
set of finished runs and the final table are those of the same rows never merged, and a
kill between writing a merged part and removing its sources duplicates no row.
"""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest

import nhmm.study.results as results_mod
from nhmm.study.results import Results


def random_rows(rng: np.random.Generator, n: int) -> list[dict]:
    """Rows like a study's: an index, a run id, a status, and summary keys that differ
    between rows (two plants' summaries), some of them ints, some floats, some missing."""
    rows = []
    for i in rng.permutation(n):
        row = {"index": int(i), "run_id": f"r{i:04d}", "status": "ok", "failed": False}
        row["summary.err"] = float(rng.normal())
        if rng.random() < 0.5:
            row["summary.slip.max"] = float(rng.random())
        if rng.random() < 0.3:
            row["summary.steps"] = int(rng.integers(1, 10_000))
        rows.append(row)
    return rows


def write_in_flushes(out, rows, rng) -> Results:
    res = Results(out)
    k = 0
    while k < len(rows):
        n = int(rng.integers(1, 4))
        res.append(rows[k : k + n])
        k += n
    return res


def test_merged_parts_hold_every_row_once_and_the_same_table(tmp_path, monkeypatch):
    rng = np.random.default_rng(27)
    rows = random_rows(rng, 150)
    compact_at = results_mod.COMPACT_AT
    merged = write_in_flushes(tmp_path / "merged", rows, np.random.default_rng(1))
    monkeypatch.setattr(results_mod, "COMPACT_AT", 10**9)  # the same flushes, never merged
    plain = write_in_flushes(tmp_path / "plain", rows, np.random.default_rng(1))
    assert len(plain.parts()) > 2 * compact_at
    assert len(merged.parts()) < len(plain.parts()) / 4
    # a part holds the union of its rows' keys (null where a row has none): compare values
    assert given(merged.rows()) == given(plain.rows()) == rows
    assert merged.done() == plain.done() == {r["run_id"] for r in rows}
    a, b = merged.consolidate(), plain.consolidate()
    assert pq.read_table(a).equals(pq.read_table(b))


def given(rows: list[dict]) -> list[dict]:
    """Rows without their null cells."""
    return [{k: v for k, v in r.items() if v is not None} for r in rows]


@pytest.mark.parametrize("removed", [0, 1])
def test_a_kill_mid_merge_duplicates_no_row(tmp_path, removed):
    """The merged part is on disk, none (or one) of its sources removed yet: each run once."""
    rng = np.random.default_rng(3)
    rows = random_rows(rng, 12)
    res = Results(tmp_path)
    for k in range(0, 12, 3):
        res.append(rows[k : k + 3])
    small = list(res.parts())
    res._write([r for p in small for r in pq.read_table(p).to_pylist()])  # the merge, cut short
    for p in small[:removed]:
        p.unlink()
    again = Results(tmp_path)
    assert sorted(r["run_id"] for r in again.rows()) == sorted(r["run_id"] for r in rows)
    table = pq.read_table(again.consolidate()).to_pylist()
    assert [r["index"] for r in table] == sorted(r["index"] for r in rows)
