"""A study law's ``hold_after_plan_s``: its window starts at the run's own plan end plus the
margin, on the law's clock (nhmm.study.law_keys), on the kinematic plant."""

from __future__ import annotations

from pathlib import Path

import pyarrow.parquet as pq
import pytest

from nhmm.errors import ScenarioError
from nhmm.study.execute import execute
from nhmm.study.spec import load_study

STUDIES = Path(__file__).resolve().parents[1] / "studies"
PLAN_S = 1.2  # the sinusoidal plan: 2 stages of 0.6 s (n = 3), a whole number of 1 ms steps
MARGIN_S = 0.3
LOG_DT = 0.001
ASTOLFI = '{ kind = "astolfi", k = 1.0, eigenvalues = [-2.0, -2.0] }'


def _study(tmp_path: Path, law: str, duration: float, samples: int = 3) -> Path:
    p = tmp_path / "s.toml"
    p.write_text(
        'version = 1\nname = "hold"\nbase = "lit_7_2_platform_sinusoidal"\n'
        f'plants = ["kinematic"]\nsamples = {samples}\nseed = 5\nduration = {duration}\n'
        f"[laws.sinusoidal]\n"
        f'"platform.controller" = {{ kind = "sinusoidal", duration = {PLAN_S} }}\n'
        f'"integration" = {{ dt = 0.001, log_dt = {LOG_DT} }}\n{law}'
        '[vary."platform.start"]\nring = [0.5, 2.0]\n'
    )
    return p


def _rows(tmp_path: Path, law: str, duration: float) -> list[dict]:
    plan = load_study(_study(tmp_path, law, duration))
    out = tmp_path / "out"
    execute(plan, out, workers=1, progress=False)
    return pq.read_table(out / "results.parquet").to_pylist()


@pytest.mark.parametrize("lam", [1.0, 0.5])
def test_window_starts_after_the_plan_ends_on_the_laws_clock(tmp_path, lam):
    """From random ring starts, re-timed by a fixed λ (the plan ends at PLAN_S / λ of run
    time): the window starts one log step at most after plan end + margin, never before
    the plan's end, and over it the error is the plan's landing error (the kinematic plan
    lands within 1e-13, docs/literature.md; 1e-9 leaves 4 orders for the 1 ms steps' sum
    of round-off), while the same run's error inside the plan is of the order of the start
    (>= 0.1 m: the ring's radius is >= 0.5 m and the plan sweeps it down to 0).
    """
    law = f"hold_after_plan_s = {MARGIN_S}\n"
    if lam != 1.0:
        law += f'"governor.lambda_fixed" = {lam}\n'
    end = PLAN_S / lam
    rows = _rows(tmp_path, law, duration=end + 1.0)
    assert len(rows) == 3
    for row in rows:
        w = "summary.window.platform_position_m."
        assert row["status"] == "ok", row["message"]
        assert end + MARGIN_S <= row[w + "start_s"] <= end + MARGIN_S + LOG_DT + 1e-9
        assert row[w + "from"] == f"plan end + {MARGIN_S:g} s (study)"
        assert row[w + "n"] > 0 and row[w + "max"] < 1e-9
        assert row["summary.window.platform_heading_rad.start_s"] == row[w + "start_s"]
        assert row["summary.settle_time_s.platform_position_m"] > 0.5 * end


def test_a_plan_that_does_not_end_in_the_run_leaves_an_empty_window(tmp_path):
    rows = _rows(tmp_path, f"hold_after_plan_s = {MARGIN_S}\n", duration=PLAN_S - 0.2)
    for row in rows:
        w = "summary.window.platform_position_m."
        assert row[w + "n"] == 0 and row[w + "max"] is None
        assert "did not end" in row[w + "from"]


@pytest.mark.parametrize(
    ("law", "words"),
    [
        ("hold_after_plan_s = -1.0\n", ["laws.sinusoidal.hold_after_plan_s", "-1.0", "[0,"]),
        ('hold_after_plan_s = "1"\n', ["hold_after_plan_s", "'1'", "number"]),
        ('hold_after_plan_s = 1.0\n"window.start_s" = 3.0\n', ["window.start_s", "one of"]),
        (
            f'hold_after_plan_s = 1.0\n"platform.controller" = {ASTOLFI}\n',
            ["hold_after_plan_s", "no plan", "astolfi"],
        ),
    ],
)
def test_bad_hold_names_the_file_key_and_value(tmp_path, law, words):
    p = tmp_path / "s.toml"
    p.write_text(
        'version = 1\nname = "hold"\nbase = "lit_7_2_platform_sinusoidal"\n'
        f'plants = ["kinematic"]\n[laws.sinusoidal]\n{law}'
    )
    with pytest.raises(ScenarioError) as err:
        load_study(p)
    for w in [str(p), *words]:
        assert w in str(err.value)


def test_controller_studies_hold_their_open_loop_from_its_plan_end():
    """The sinusoidal laws of the controller studies hold from their plans' ends; the
    other laws keep their fixed windows."""
    for name in ("controllers_platform", "controllers_arm"):
        plan = load_study(STUDIES / f"{name}.toml")
        assert plan.holds["sinusoidal"] == 1.0
        assert plan.scenarios["sinusoidal"].window.start_s is None
        others = {k: v for k, v in plan.holds.items() if k != "sinusoidal"}
        assert set(others.values()) == {None}
