"""The Python API: the README's example runs, overrides validate, arrays are labelled."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import nhmm
from nhmm.state import Q

ROOT = Path(__file__).resolve().parents[1]


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## Python API.*?```python\n(.*?)```", text, re.S)
    assert block, "README has a Python API section with a python block"
    return block.group(1)


def test_readme_three_line_example_runs():
    code = readme_example()
    assert len([ln for ln in code.splitlines() if ln.strip()]) == 3
    scope: dict = {}
    exec(code.replace("duration=2.0", "duration=0.05"), scope)
    df = scope["df"]
    assert list(df.columns[:8]) == ["x", "y", "theta", "theta1", "theta2", "theta3", "phi", "rho"]
    assert df.index.name == "t" and len(df) == 51


def test_overrides_validate_with_the_file_messages():
    sc = nhmm.load_scenario("paper_7_1_arm_astolfi")
    assert sc.with_overrides({"arm.controller.k": 2.0}).arm.controller.k == 2.0
    assert sc.with_overrides({}) == sc
    with pytest.raises(nhmm.ScenarioError, match=r"key 'arm.controller.k' = 'fast'"):
        sc.with_overrides({"arm.controller.k": "fast"})
    with pytest.raises(nhmm.ScenarioError, match=r"key 'arm.controller.kk' = 1: unknown key"):
        sc.with_overrides({"arm.controller.kk": 1})
    with pytest.raises(nhmm.ScenarioError, match=r"key 'duration' = True"):
        sc.with_overrides({"duration": True})


def test_columns_are_named_from_the_state_layout():
    res = nhmm.simulate("paper_7_1_arm_ncs", plant="ideal", duration=0.02)
    cols = res.arrays_by_name()
    with pytest.warns(nhmm.NhmmDeprecationWarning, match="arrays_by_name"):
        old = res.columns()  # the old name: the same arrays, and a warning naming the new
    assert old.keys() == cols.keys() and all(np.array_equal(old[k], cols[k]) for k in cols)
    assert np.array_equal(cols["theta2"], res.q[:, Q.THETA2])
    assert np.array_equal(cols["eta2_ref"], res.zeta_ref[:, 3])
    assert {f"torque.{n}" for n in res.torque_names} <= set(cols)
    s = nhmm.summarize(res)
    kin = nhmm.simulate("paper_7_1_arm_ncs", duration=0.02)
    assert set(nhmm.drift(res, kin)) >= {"theta1", "arm_max_joint_rad"}
    table = nhmm.compare([kin, res])
    assert [r["run"] for r in table.rows] == [
        "paper_7_1_arm_ncs (kinematic)",
        "paper_7_1_arm_ncs (ideal)",
    ]
    assert table.rows[1]["final_arm_max_joint_rad"] == s["errors"]["arm_max_joint_rad"]


def test_compare_and_the_other_path_arguments_take_a_str(tmp_path):
    """out_dir, record_dir and a study's folder as str (not only Path)."""
    kin = nhmm.simulate("paper_7_1_arm_ncs", duration=0.02, record_dir=str(tmp_path / "rec"))
    assert (tmp_path / "rec" / "run.mcap").is_file()
    cmp = nhmm.compare([kin], out_dir=str(tmp_path / "cmp"))
    assert (tmp_path / "cmp" / "compare.json").is_file() and cmp.plots
    run = nhmm.run_to_folder("paper_7_1_arm_ncs", duration=0.02, out_dir=str(tmp_path / "r"))
    assert (tmp_path / "r" / "summary.json").is_file() and run.out_dir == tmp_path / "r"
    cmp2 = nhmm.compare([str(tmp_path / "r")], out_dir=str(tmp_path / "cmp2"))
    assert cmp2.rows[0]["run"] == "paper_7_1_arm_ncs (kinematic)"


@pytest.mark.parametrize(
    ("duration", "reached"),
    [(0.5, False), (20.0, True)],  # the NCS plan ends at T = 10 s; 0.5 s: far from it
)
def test_one_status_vocabulary(duration, reached):
    """res.status is summary.json's status; res.reached its reached, per part."""
    res = nhmm.simulate("paper_7_1_arm_ncs", duration=duration)
    s = nhmm.summarize(res)
    assert res.completed
    assert res.status == s["status"]
    assert res.reached == s["reached"]
    assert res.reached["arm"]["reached"] is reached
    if reached:
        assert res.status == "ok"
    else:
        assert res.status.startswith("target not reached: arm_max_joint_rad = ")


def test_a_run_that_stops_early_says_why_and_not_the_targets():
    """A run stopped by an error: its outcome is the status, whatever its errors."""
    sc = nhmm.load_scenario("paper_7_1_arm_astolfi")  # φ barely moves: θ1 leaves its chart
    res = nhmm.simulate(sc.with_overrides({"arm.phi_target": 0.05}))
    assert not res.completed
    assert res.status == res.outcome == nhmm.summarize(res)["status"]
    assert not res.status.startswith(("ok", "target"))
