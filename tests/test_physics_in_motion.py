"""The raw cost a closed loop is measured against (``benchmarks/physics_in_motion.py``):
MuJoCo's own calls replayed on the closed loop's own trajectory are that trajectory, bit
for bit: nothing left out but nhmm's control, slip meter, checks and logging."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from nhmm.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from physics_in_motion import record, replay, replay_native  # noqa: E402


@pytest.mark.parametrize(
    ("name", "compensate"),
    [
        ("paper_7_1_arm_astolfi", True),
        ("paper_7_1_arm_astolfi", False),
        ("lit_7_1_arm_homogeneous", True),
        ("paper_7_2_platform_astolfi", True),  # governed: its Python steps too
    ],
)
def test_the_replay_is_the_closed_loop_bit_for_bit(name, compensate):
    # nhmm's control writes only ctrl, its slip meter and log only read, and mj_step1 does
    # not read ctrl: MuJoCo's two calls with the rolling compensation between them, from a
    # control step's state with its ctrl, are that control step to the last bit
    sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    tr = record(sc.with_overrides({"mujoco.compensate_rolling": compensate}), 0.05, 0.08)
    assert len(tr.ctrls) == 30 and tr.states.shape[0] == 31
    assert np.any(tr.ctrls != 0.0)  # the closed loop drives the robot
    assert replay(tr, check=True) > 0.0


@pytest.mark.parametrize(
    "name", ["paper_7_1_arm_astolfi", "lit_7_1_arm_homogeneous", "paper_7_2_platform_astolfi"]
)
def test_the_compiled_replay_is_the_closed_loop_bit_for_bit(name):
    sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    tr = record(sc, 0.05, 0.08)
    assert replay_native(tr) > 0.0  # it checks the last state, bit for bit
