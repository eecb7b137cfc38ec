"""The raw cost a closed loop is measured against (``benchmarks/physics_in_motion.py``):
raw ``mj_step`` replayed on the closed loop's own trajectory is MuJoCo's own step of the
same physics, nothing left out but nhmm's work."""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from nhmm.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from physics_in_motion import SPEC, record, replay  # noqa: E402


def _replayed(tr, i: int) -> np.ndarray:
    """The state after replaying control step i of the trajectory."""
    m, d = tr.plant.model, tr.plant.data
    mujoco.mj_setState(m, d, tr.states[i], SPEC)
    d.ctrl[:] = tr.ctrls[i]
    for _ in range(tr.substeps):
        mujoco.mj_step(m, d)
    out = np.zeros_like(tr.states[i])
    mujoco.mj_getState(m, d, out, SPEC)
    return out


@pytest.mark.parametrize(
    "name", ["paper_7_1_arm_astolfi", "lit_7_1_arm_homogeneous", "paper_7_2_platform_astolfi"]
)
def test_without_the_rolling_compensation_the_replay_is_the_closed_loop_bit_for_bit(name):
    # nhmm's control only writes ctrl, the slip meter and the log only read: with the
    # J̇q̇ compensation off, mj_step from a control step's state with its ctrl is that
    # control step, to the last bit (mj_step = mj_step1 + mj_step2 for this integrator)
    sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    tr = record(sc.with_overrides({"mujoco.compensate_rolling": False}), 0.05, 0.08)
    assert len(tr.states) == 30 and tr.ctrls.shape == (30, tr.plant.model.nu)
    assert np.any(tr.ctrls != 0.0)  # the closed loop drives the robot
    for i in range(len(tr.states) - 1):
        assert np.array_equal(_replayed(tr, i), tr.states[i + 1]), i


def test_with_the_compensation_the_replay_leaves_the_trajectory_by_its_term_only():
    # the compensation edits the rolling rows' aref only, by (J - J_prev) q̇ / h: one control
    # step (2 physics steps) without it moves q by far less than the step's own motion
    # (measured on this window: at most 6.9e-6, where a control step moves q by up to 1e-2,
    # q̇ about 10 over 1 ms; the bound 1e-4 leaves a factor 14)
    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_astolfi.toml")
    tr = record(sc, 0.05, 0.1)
    nq = tr.plant.model.nq
    worst = max(
        np.max(np.abs(_replayed(tr, i)[1 : 1 + nq] - tr.states[i + 1][1 : 1 + nq]))
        for i in range(len(tr.states) - 1)
    )
    moved = np.max(np.abs(tr.states[-1][1 : 1 + nq] - tr.states[0][1 : 1 + nq]))
    assert 0.0 < worst < 1e-4 and moved > 1e-3
    assert replay(tr) > 0.0
