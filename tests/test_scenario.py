import pytest

from conftest import SCENARIOS, base_scenario
from nhmm.errors import ScenarioError
from nhmm.scenario import load_scenario, parse_scenario

BUNDLED = sorted(SCENARIOS.glob("*.toml"))
PAPER = {
    "paper_7_2_platform_astolfi",
    "paper_7_2_platform_zhang_hirschorn",
    "paper_7_1_arm_astolfi",
    "paper_7_1_arm_ncs",
}


def test_paper_scenarios_are_bundled():
    assert PAPER <= {p.stem for p in BUNDLED}


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_bundled_scenarios_validate(path):
    sc = load_scenario(path)
    assert sc.name == path.stem


def write(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


GOOD = """version = 1
name = "x"
duration = 1.0
[robot]
a2 = 1.0
a3 = 1.0
[integration]
dt = 0.001
[platform]
start = [1.0, 1.0, 1.0]
[platform.controller]
kind = "astolfi"
k = 1.0
"""


def test_good_file_loads(tmp_path):
    assert load_scenario(write(tmp_path, GOOD)).duration == 1.0


@pytest.mark.parametrize(
    ("edit", "key", "value", "allowed"),
    [
        (
            ("k = 1.0", "k = -1.0"),
            "platform.controller.k",
            "-1.0",
            "greater than or equal to 0.001",
        ),
        (("k = 1.0", 'k = "fast"'), "platform.controller.k", "'fast'", "valid number"),
        (("k = 1.0", "k = 1.0\nkk = 2"), "platform.controller.kk", "2", "unknown key"),
        (('kind = "astolfi"', 'kind = "pid"'), "platform.controller", "", "astolfi"),
        (("a3 = 1.0", "a3 = 0.0"), "robot.a3", "0.0", "greater than or equal to 0.001"),
        (("a3 = 1.0\n", ""), "robot.a3", "(missing)", "required"),
        (("version = 1", "version = 2"), "version", "2", "1"),
        (("[robot]", "[mujoco]\ntimestep = 0.002\n[robot]"), "mujoco.timestep", "0.002", "0.001"),
        (
            ("[robot]", '[mujoco]\narm_feedback = "links"\n[robot]'),
            "mujoco.arm_feedback",
            "'links'",
            "gear_wheels",
        ),
    ],
)
def test_errors_name_file_key_value_and_allowed(tmp_path, edit, key, value, allowed):
    p = write(tmp_path, GOOD.replace(*edit))
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    msg = str(info.value)
    assert str(p) in msg
    assert f"'{key}" in msg
    assert value in msg
    assert allowed in msg


def test_arm_outside_chart_and_phi_rejected():
    arm = {
        "start_deg": [-10, 95, -10],
        "target_deg": [10, 10, 10],
        "phi_target": 2.0,
        "controller": {"kind": "astolfi", "k": 1.0},
    }
    with pytest.raises(ScenarioError, match=r"start_deg\[1\] = 95"):
        parse_scenario(base_scenario(arm=arm), "mem.toml")
    arm2 = {**arm, "start_deg": [-10, -10, -10], "phi_target": 0.0}
    with pytest.raises(
        ScenarioError, match=r"key 'arm.phi_target' = 0.0: .*phi_target - phi_start = 0"
    ):
        parse_scenario(base_scenario(arm=arm2), "mem.toml")


def test_not_toml_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(write(tmp_path, "version = = 1"))
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.toml")
