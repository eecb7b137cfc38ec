"""Studies (nhmm.study): the plan, determinism over workers and engines, resume after
SIGKILL, failed runs as rows, the report."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from nhmm.errors import NhmmError, ScenarioError
from nhmm.study.execute import WALL_COLUMNS, execute
from nhmm.study.report import report
from nhmm.study.results import Results, status
from nhmm.study.spec import load_study, parameter_sets

ROOT = Path(__file__).resolve().parents[1]

TINY = """
version = 1
name = "tiny"
base = "paper_7_2_platform_astolfi"
plants = ["kinematic", "mujoco"]
samples = 3
seed = 5
duration = {duration}
rank_by = "errors.platform_position_m"

[laws.astolfi]

[laws.slow]
"platform.controller" = {{ kind = "astolfi", k = 0.5, eigenvalues = [-1.0, -1.0] }}

[vary."platform.start"]
ring = [0.5, 2.0]
[vary."perturbation.chassis_mass"]
values = [0.9, 1.1]
"""


def write_study(tmp_path: Path, text: str = TINY, duration: float = 0.2, name: str = "s") -> Path:
    p = tmp_path / f"{name}.toml"
    p.write_text(text.format(duration=duration))
    return p


def table_without_wall(out: Path) -> list[dict]:
    rows = pq.read_table(out / "results.parquet").to_pylist()
    return [{k: v for k, v in r.items() if k not in WALL_COLUMNS} for r in rows]


def test_the_plan_crosses_grid_draws_laws_and_plants(tmp_path):
    """2 grid values × 3 draws = 6 parameter sets, each run for 2 laws × 2 plants; the
    draws depend on (seed, sample) only: the same with a larger study."""
    plan = load_study(write_study(tmp_path))
    assert len(plan.runs) == 2 * 3 * 2 * 2
    assert [r.run_id for r in plan.runs[:4]] == [
        "000000-astolfi-kinematic",
        "000001-astolfi-mujoco",
        "000002-slow-kinematic",
        "000003-slow-mujoco",
    ]
    sets = parameter_sets(plan.study)
    assert [s["perturbation.chassis_mass"] for s in sets] == [0.9] * 3 + [1.1] * 3
    for s in sets:
        x, y, th = s["platform.start"]
        assert 0.5 <= (x * x + y * y) ** 0.5 <= 2.0 and -3.15 < th < 3.15
    bigger = plan.study.model_copy(update={"samples": 5})
    assert parameter_sets(bigger)[:3] == sets[:3]


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        ("samples = 3", "samples = 0"),
        ('plants = ["kinematic", "mujoco"]', 'plants = ["kinematic", "moon"]'),
        ("ring = [0.5, 2.0]", "ring = [0.5, 2.0]\nuniform = [0, 1]"),
        ('"platform.controller"', '"platform.controler"'),
    ],
)
def test_bad_study_files_are_refused_naming_the_key(tmp_path, edit, match):
    text = TINY.replace(edit, match)
    with pytest.raises(ScenarioError) as info:
        load_study(write_study(tmp_path, text))
    msg = str(info.value)
    assert "s.toml" in msg
    assert any(k in msg for k in ("samples", "plants", "vary", "laws.slow", "controler"))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The tiny study with one worker: the reference table."""
    tmp = tmp_path_factory.mktemp("ref")
    plan = load_study(write_study(tmp))
    execute(plan, tmp / "out", workers=1, progress=False)
    return plan, tmp / "out"


def test_same_table_with_two_workers(reference, tmp_path):
    plan, ref = reference
    execute(plan, tmp_path / "out", workers=2, progress=False)
    assert table_without_wall(tmp_path / "out") == table_without_wall(ref)


ARM_STUDY = """
version = 1
name = "arm"
base = "paper_7_1_arm_ncs"
plants = ["mujoco"]
samples = 4
seed = 2
duration = {duration}

[laws.ncs]

[vary."perturbation.link_mass"]
uniform = [0.9, 1.1]

[vary."platform.start"]
ring = [0.0, 0.01]
"""


def test_same_table_in_batches(tmp_path):
    """A study's mujoco runs in batches of robots (``--batch``: the compiled runs stepped
    together, nhmm.run_batch) give the table the one-run-at-a-time engine gives."""
    plan = load_study(write_study(tmp_path, ARM_STUDY, duration=0.1))
    execute(plan, tmp_path / "one", workers=1, progress=False)
    execute(plan, tmp_path / "batched", workers=2, progress=False, batch=3)
    one, batched = table_without_wall(tmp_path / "one"), table_without_wall(tmp_path / "batched")
    assert len(one) == 4 and not any(r["failed"] for r in one)  # 0.1 s: targets not reached
    assert sorted(batched, key=lambda r: r["index"]) == sorted(one, key=lambda r: r["index"])


def test_same_table_on_a_dask_cluster(reference, tmp_path):
    from distributed import Client, LocalCluster

    plan, ref = reference
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        execute(plan, tmp_path / "out", scheduler=client, progress=False)
    assert table_without_wall(tmp_path / "out") == table_without_wall(ref)


def test_rows_hold_parameters_and_every_summary_scalar(reference):
    plan, ref = reference
    rows = pq.read_table(ref / "results.parquet").to_pylist()
    assert [r["index"] for r in rows] == list(range(len(plan.runs)))
    r = rows[1]
    assert r["plant"] == "mujoco" and r["param.perturbation.chassis_mass"] == 0.9
    assert "summary.slip.wheel_friction_use_max" in r and "summary.errors.platform_position_m" in r
    assert r["summary.perturbation.chassis_mass"] == 0.9  # the plant applied it
    assert rows[0]["plant"] == "kinematic"  # it has no use for masses, and says so
    assert rows[0]["summary.perturbation.not_applied"] == '["chassis_mass"]'


def test_a_failing_run_is_a_row_and_the_study_finishes(tmp_path):
    """A parameter the plant refuses (trains 4× stiffer at a 1 ms physics step) is a row
    with its status and message; the other runs complete."""
    text = TINY.replace(
        '[vary."perturbation.chassis_mass"]\nvalues = [0.9, 1.1]',
        '[vary."perturbation.train_stiffness"]\nvalues = [1.0, 4.0]',
    ).replace("[laws.astolfi]", '[laws.astolfi]\n"mujoco.timestep" = 0.001')
    text = text.replace('base = "paper_7_2_platform_astolfi"', 'base = "feedback_7_1_arm"')
    slow = '"platform.controller" = { kind = "astolfi", k = 0.5, eigenvalues = [-1.0, -1.0] }'
    text = text.replace(f"[laws.slow]\n{slow}", "")
    text = text.replace('[vary."platform.start"]\nring = [0.5, 2.0]', "")
    plan = load_study(write_study(tmp_path, text, duration=0.01))
    counts = execute(plan, tmp_path / "out", workers=2, progress=False)
    rows = pq.read_table(tmp_path / "out" / "results.parquet").to_pylist()
    assert len(rows) == len(plan.runs) == counts["asked"]
    bad = [r for r in rows if r["failed"]]
    assert {r["plant"] for r in bad} == {"mujoco"}
    assert all(r["param.perturbation.train_stiffness"] == 4.0 for r in bad)
    assert all("perturbation.train_stiffness" in r["message"] for r in bad)
    assert status(tmp_path / "out")["failed"] == len(bad) == counts["failed"] == 3


def test_resume_after_sigkill_loses_and_duplicates_no_row(tmp_path):
    """Kill -9 `nhmm study run` after its first parts are on disk; run it again: every
    planned run is there once, and the rows written before the kill are kept as they were
    (not run again: same wall_s)."""
    study = write_study(tmp_path, duration=20.0)  # parts are on disk before its end
    out = tmp_path / "out"
    cmd = [
        sys.executable,
        "-m",
        "nhmm.cli",
        "study",
        "run",
        str(study),
        "--out",
        str(out),
        "--workers",
        "1",
        "--quiet",
    ]
    proc = subprocess.Popen(cmd, cwd=tmp_path, start_new_session=True)
    results = out / "results"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(results.glob("part-*.parquet")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {r["run_id"]: r["wall_s"] for r in Results(out).rows()}
    assert 0 < len(before) < 24
    subprocess.run(cmd, cwd=tmp_path, check=True, capture_output=True)
    rows = pq.read_table(out / "results.parquet").to_pylist()
    ids = [r["run_id"] for r in rows]
    assert len(ids) == len(set(ids)) == 24
    for r in rows:
        if r["run_id"] in before:
            assert r["wall_s"] == before[r["run_id"]]


@pytest.mark.parametrize("change", [("seed = 5", "seed = 6"), ("k = 0.5", "k = 0.6")])
def test_another_study_in_the_same_folder_is_refused(reference, tmp_path, change):
    """Other parameters (seed), or the same parameters with another law's keys: refused."""
    _, ref = reference
    other = load_study(write_study(tmp_path, TINY.replace(*change)))
    with pytest.raises(NhmmError, match="another study"):
        execute(other, ref, workers=1, progress=False)


def test_report_writes_figures_and_a_table(reference):
    _, ref = reference
    files = report(ref)
    names = {p.name for p in files}
    assert {"errors_ecdf.png", "report.md", "turns.png", "vs_platform_start.png"} <= names
    md = (ref / "report" / "report.md").read_text()
    # the error and turn tables have a row per law and plant; the leaderboard, one table per
    # plant, a row per law with its "n of N" runs
    for plant in ("kinematic", "mujoco"):
        assert md.count(f"| astolfi | {plant} |") == 2
    assert md.count("| astolfi | 6 of 6 |") == 2 and "| slow | mujoco | 6 |" in md
    assert "## Leaderboard per plant" in md


def test_cli_status_and_limit(tmp_path):
    from nhmm.cli import main

    study = write_study(tmp_path)
    out = tmp_path / "out"
    assert (
        main(
            [
                "study",
                "run",
                str(study),
                "--out",
                str(out),
                "--limit",
                "3",
                "--quiet",
                "--workers",
                "1",
            ]
        )
        == 0
    )
    assert status(out)["finished"] == 3
    assert main(["study", "status", str(out)]) == 0
    assert main(["study", "status", str(tmp_path)]) == 2  # not a study folder


def test_report_in_paper_style_writes_vector_figures(reference):
    _, ref = reference
    files = report(str(ref), style="paper")
    assert {"errors_ecdf.pdf", "errors_ecdf.svg", "turns.pdf"} <= {p.name for p in files}
    assert b"/FontFile2" in (ref / "report" / "errors_ecdf.pdf").read_bytes()


def test_limit_says_that_record_worst_is_skipped(tmp_path, capsys):
    from nhmm.cli import main

    study = write_study(tmp_path, TINY.replace("seed = 5", "seed = 5\nrecord_worst = 1"))
    args = ["study", "run", str(study), "--out", str(tmp_path / "out"), "--workers", "1"]
    assert main([*args, "--limit", "1", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "record_worst = 1 skipped under --limit" in err
    assert not (tmp_path / "out" / "recordings").exists()
