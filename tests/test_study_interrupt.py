"""Studies under Ctrl-C and under a lost worker: `nhmm study run` stops within 2 s of a
SIGINT (to its PID or to its process group), keeps every finished run, rewrites
results.parquet whole, says how many runs are saved and exits 130; a Dask worker killed
mid-run costs no row."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from conftest import sigint_as_at_a_terminal
from nhmm.study.execute import WALL_COLUMNS, execute
from nhmm.study.results import Results
from nhmm.study.spec import load_study

STUDY = """
version = 1
name = "ctrl_c"
base = "paper_7_2_platform_astolfi"
plants = ["mujoco"]
samples = {samples}
seed = 3
duration = {duration}
rank_by = "errors.platform_position_m"

[laws.astolfi]

[vary."platform.start"]
ring = [0.5, 2.0]
"""

N_RUNS = 60
RUN_S = 8.0
"""Runs of the interrupted study and their simulated time: the first part is on disk after
2 s (FLUSH_S) of rows, and Ctrl-C must come while runs are left. A governed 7.2 run costs
about 0.25 s of wall per 8 s here (16,000 physics steps, the governor compiled), so the
study takes about 8 s on 2 workers: runs are left at the first part on a machine up to
three times as fast. (With 12 runs of 2 s it ended within the first flush once the
governor's rate choice was compiled.)"""

EXIT_WITHIN_S = 2.0
"""The issue's bound on the time from SIGINT to the process's exit [s]."""


def write(tmp_path: Path, samples: int, duration: float) -> Path:
    p = tmp_path / "study.toml"
    p.write_text(STUDY.format(samples=samples, duration=duration))
    return p


def rows_of(path: Path) -> list[dict]:
    return pq.read_table(path).to_pylist()


@pytest.mark.parametrize("to_group", [False, True], ids=["pid", "process_group"])
def test_sigint_stops_within_2_s_and_keeps_every_finished_run(tmp_path, to_group):
    study = write(tmp_path, samples=N_RUNS, duration=RUN_S)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "nhmm.cli", "study", "run", str(study), "--out", str(out)]
    cmd += ["--workers", "2", "--quiet"]
    proc = subprocess.Popen(
        cmd,
        cwd=tmp_path,
        start_new_session=True,
        preexec_fn=sigint_as_at_a_terminal,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    results = out / "results"
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and not list(results.glob("part-*.parquet")):
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    assert list(results.glob("part-*.parquet")), "no run finished in 180 s"
    t0 = time.monotonic()
    if to_group:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    took = time.monotonic() - t0
    print(f"SIGINT to {'group' if to_group else 'pid'}: exit after {took:.2f} s")
    assert proc.returncode == 130, stderr
    assert took < EXIT_WITHIN_S, f"exit {took:.2f} s after SIGINT"
    assert "Traceback" not in stderr
    parts = Results(out).rows()
    table = rows_of(out / "results.parquet")
    ids = [r["run_id"] for r in table]
    assert len(ids) == len(set(ids)) == len(parts)  # results.parquet: every part's row, once
    assert 0 < len(table) < N_RUNS
    assert not any(r["status"].startswith("interrupted") for r in table)  # a cut run: no row
    assert f"{len(table)} of {N_RUNS} runs saved" in stderr
    assert "run the same command to resume" in stderr
    if to_group:
        return  # the resume, once (after the PID's SIGINT) is enough
    # the resume runs exactly the rest
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{N_RUNS - len(table)} runs now, {len(table)} already done" in done.stdout
    assert sorted(r["run_id"] for r in rows_of(out / "results.parquet")) == sorted(
        r.run_id for r in load_study(study).runs
    )


def without_wall(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in WALL_COLUMNS} for r in rows]


def test_a_killed_dask_worker_loses_no_run(tmp_path):
    """SIGKILL one of two worker processes while it holds runs: the scheduler gives them
    to the other (or to the restarted) worker; the table equals one worker's."""
    from distributed import Client, LocalCluster

    plan = load_study(write(tmp_path, samples=8, duration=1.0))
    execute(plan, tmp_path / "ref", workers=1, progress=False)
    killed: dict[str, object] = {}

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        pids = client.run(os.getpid)  # worker address -> its process id

        def kill_a_busy_worker() -> None:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                busy = [a for a, keys in client.processing().items() if keys and a in pids]
                if busy:
                    time.sleep(0.3)  # into the run
                    addr = busy[0]
                    killed["tasks"] = len(client.processing().get(addr, ()))
                    os.kill(pids[addr], signal.SIGKILL)
                    killed["pid"] = pids[addr]
                    return
                time.sleep(0.02)

        killer = threading.Thread(target=kill_a_busy_worker)
        killer.start()
        counts = execute(plan, tmp_path / "out", scheduler=client, progress=False)
        killer.join()
    assert killed.get("tasks", 0) > 0, "the worker was killed while it held runs"
    with pytest.raises(ProcessLookupError):
        os.kill(int(killed["pid"]), 0)  # type: ignore[call-overload]
    assert counts["ran"] == len(plan.runs) == 8
    out = rows_of(tmp_path / "out" / "results.parquet")
    assert without_wall(out) == without_wall(rows_of(tmp_path / "ref" / "results.parquet"))
