"""``make bench`` runs: every measurement of ``benchmarks/run.py``, once, on tiny runs.

A benchmark that only runs under ``make bench`` breaks unseen (the batch measurement
asserted an old status word for a whole round). ``--quick`` takes every code path of
the full benchmark with sizes that cost seconds; the numbers it writes measure nothing,
so only their shape is checked: every ratio key, as the median and spread of its pairs.
"""

from __future__ import annotations

import ast
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks" / "run.py"


def ratio_keys() -> tuple[str, ...]:
    """``RATIO_KEYS`` of the benchmark, read from its source (importing it would run
    nothing, but would put a module named ``run`` on the path of every other test)."""
    for node in ast.parse(BENCH.read_text("utf-8")).body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "RATIO_KEYS":
            return tuple(ast.literal_eval(node.value))
    raise AssertionError("benchmarks/run.py has no RATIO_KEYS")


@pytest.mark.slow
def test_every_benchmark_runs_and_reports_each_ratio_with_its_spread(tmp_path):
    out = tmp_path / "results.json"
    committed = ROOT / "benchmarks" / "results.json"
    before = committed.stat().st_mtime_ns if committed.exists() else None  # git-ignored
    proc = subprocess.run(
        [sys.executable, str(BENCH), "--quick", str(out)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    after = committed.stat().st_mtime_ns if committed.exists() else None
    assert after == before, "--quick must not write benchmarks/results.json"
    got = json.loads(out.read_text())
    keys = ratio_keys()
    assert len(keys) >= 10
    for key in keys:
        if key == "kinematic_batch_ratio_to_peer":  # the peer's venv is make bench's own
            assert got[key] is None
            continue
        stats = got[key]
        assert set(stats) == {"median", "min", "max", "n"}, key
        assert stats["n"] >= 1 and math.isfinite(stats["median"]), key
        # no sign: a quick run's differenced walls (2D s minus D s) are noise, may be < 0
        assert stats["min"] <= stats["median"] <= stats["max"], key
    check_scale_keys(got)


def check_scale_keys(got: dict) -> None:
    """Issue 27's keys: a share, every bundled scenario's ratio with its path, a projection
    beside its floor, and a peak RSS (a process of nhmm holds more than its interpreter)."""
    scenarios = {p.stem for p in (ROOT / "scenarios").glob("*.toml")}
    assert set(got["native_coverage_why"]) == scenarios
    native = [k for k, v in got["native_coverage_why"].items() if v["why_not"] is None]
    assert got["native_coverage"] == len(native) / len(scenarios)
    by_scenario = got["closed_loop_ratio_to_raw_by_scenario"]
    assert set(by_scenario) == scenarios
    for name, stats in by_scenario.items():
        beside = ("from_python", "at_rest", "motion_over_rest")
        assert set(stats) == {"median", "min", "max", "n", "native", *beside}, name
        assert stats["native"] == (name in native)
        for spread in (stats, *(stats[k] for k in beside)):
            assert spread["min"] <= spread["median"] <= spread["max"], name
    sample = got["study_10k_sample"]
    assert sample["runs"] >= 1 and sample["physics_steps"] > 0
    assert 0 < got["study_10k_raw_floor_h"] and 0 < got["study_10k_projected_h"]
    assert got["peak_rss_mib_recorded_10s"] > 50


def test_bench_refuses_unknown_arguments():
    proc = subprocess.run(
        [sys.executable, str(BENCH), "--fast"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode != 0 and "usage" in proc.stderr
