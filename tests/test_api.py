"""The Python API: the README's example runs, overrides validate, arrays are labelled."""

from __future__ import annotations

import re
import subprocess
import sys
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
    cols = res.columns()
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


def test_examples_run(tmp_path):
    for script, args in (
        ("quickstart.py", ["0.05"]),
        ("open_loop_vs_feedback.py", ["0.2", str(tmp_path / "cmp")]),
    ):
        proc = subprocess.run(
            [sys.executable, str(ROOT / "examples" / script), *args],
            capture_output=True,
            text=True,
            cwd=tmp_path,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / "cmp" / "errors_arm.png").read_bytes()[:4] == b"\x89PNG"
