import numpy as np

from nhmm.metrics import TURN_PATH_TOL, count_turns, reversals, settle_time


def test_turns_of_a_cusp_count_once():
    t = np.linspace(0, 2, 2001)
    s = t - 0.5 * t * t  # v = 1 - t reverses at t = 1: x and y turn at the same instant
    x, y = s * np.cos(0.3), s * np.sin(0.3)
    assert count_turns(t, x, y) == {"x": 1, "y": 1, "total": 1}


def test_turns_ignore_standstill_and_separate_instants():
    t = np.linspace(0, 3, 3001)
    x = np.where(t < 1, t, np.where(t < 1.5, 1.0, t - 0.5))  # a stop is not a turn
    y = -np.cos(2 * np.pi * t / 2) / np.pi  # ẏ = sin(π t): y turns at t = 1, 2
    got = count_turns(t, x, y)
    assert got["x"] == 0
    assert got["y"] == 2
    assert got["total"] == 2


def test_turns_ignore_a_creep_below_the_tolerance():
    t = np.linspace(0, 1, 1001)
    creep = 0.2 * TURN_PATH_TOL * np.sin(40 * t)  # reverses 12 times, each by 0.4 tol
    assert reversals(t, creep).size == 0
    # the same wiggle 10x larger (4 tol each way) is 12 turns
    assert reversals(t, 10 * creep).size == 12


def test_settle_time():
    t = np.linspace(0, 10, 101)
    err = np.exp(-t)
    ts = settle_time(t, err, 1e-3)
    assert ts is not None
    assert abs(ts - np.log(1e3)) <= 0.1
    assert settle_time(t, np.ones_like(t), 1e-3) is None


def test_compare_tags_runs_of_the_same_scenario_and_plant(tmp_path):
    """Two runs of one scenario on one plant (other settings) get their folder as a tag."""
    from nhmm.comparison import Run, table

    def run(folder, plant):
        s = {"name": "s", "plant": plant, "status": "ok", "errors": {}, "final": {}}
        return Run(tmp_path / folder, s, {})

    runs = [run("kin", "kinematic"), run("joints", "mujoco"), run("gear_wheels", "mujoco")]
    labels = [r["run"] for r in table(runs)]
    assert labels == ["s (kinematic)", "s (mujoco, joints)", "s (mujoco, gear_wheels)"]
