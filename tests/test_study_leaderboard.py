"""The controller studies (studies/controllers_*.toml), the study keys they use (``order``,
``cross``, ``open_loop``), their leaderboards and coupling tables, and their determinism
over the number of workers."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from nhmm.errors import ScenarioError
from nhmm.study import coupling, leaderboard
from nhmm.study.execute import WALL_COLUMNS, execute
from nhmm.study.spec import load_study

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


HEAD = 'version = 1\nname = "t"\nbase = "paper_7_2_platform_astolfi"\nplants = ["kinematic"]\n'


def test_controller_studies_use_the_bundled_starts_and_pairs():
    """The comparison runs on the same seeded starts / pairs as starts_7_2 / arm_targets_7_1."""
    for mine, theirs in (
        ("controllers_platform", "starts_7_2"),
        ("controllers_arm", "arm_targets_7_1"),
    ):
        a, b = load_study(STUDIES / f"{mine}.toml"), load_study(STUDIES / f"{theirs}.toml")
        sets_a = {r.sample: r.params for r in a.runs}
        sets_b = {r.sample: r.params for r in b.runs}
        assert sets_a == sets_b
    plat = load_study(STUDIES / "controllers_platform.toml")
    assert len(plat.runs) == 7 * 2 * 100
    # order plant, law, sample: the first 700 runs are the kinematic plant's
    assert {r.plant for r in plat.runs[:700]} == {"kinematic"}
    assert plat.runs[699].law == "zhang_hirschorn"


def test_coupling_study_is_the_product_of_the_law_axes():
    plan = load_study(STUDIES / "controllers_coupling.toml")
    labels = list(plan.scenarios)
    assert len(labels) == 7 * 10 and labels[0] == "astolfi+ncs_polynomial"
    sc = plan.scenario_of(plan.runs[labels.index("homogeneous+sampled_steering")])
    assert sc.platform.controller.kind == "homogeneous"
    assert sc.arm.controller.kind == "sampled_steering"
    assert sc.duration == 60.0 and sc.window.start_s == 50.0


def test_default_order_is_unchanged():
    """Studies without ``order`` keep their run ids (a resume of an older folder still works)."""
    plan = load_study(STUDIES / "starts_7_2.toml")
    assert [(r.sample, r.law, r.plant) for r in plan.runs[:4]] == [
        (0, "zhang_hirschorn", "kinematic"),
        (0, "zhang_hirschorn", "mujoco"),
        (0, "astolfi", "kinematic"),
        (0, "astolfi", "mujoco"),
    ]


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        ('order = ["plant", "law", "law"]\n[laws.a]\n', ["order", "each of"]),
        ('order = ["plant", "law"]\n[laws.a]\n', ["order"]),
        ('open_loop = "b"\n[laws.a]\n', ["open_loop", "'b'", "not a law"]),
        ("[laws.a]\n[cross.x.b]\n[cross.y.c]\n", ["exactly one of 'laws'"]),
        ("[cross.x.b]\n", ["exactly 2"]),
        (
            "[cross.x.b]\nduration = 2.0\n[cross.y.c]\nduration = 3.0\n",
            ["cross.x.b", "cross.y.c", "duration"],
        ),
        ('[cross.x.b]\n[cross."y+".c]\n', ["'y+'", "letters"]),
    ],
)
def test_bad_keys_are_named(tmp_path, extra, words):
    with pytest.raises(ScenarioError) as err:
        load_study(_write(tmp_path, HEAD + extra))
    for w in words:
        assert w in str(err.value)
    assert "s.toml" in str(err.value)


def _row(law, sample, plant="kinematic", **summary):
    row = {"law": law, "plant": plant, "sample": sample, "index": sample, "failed": False}
    row.update({f"summary.{k}": v for k, v in summary.items()})
    return row


def test_leaderboard_figures():
    """Reached fraction, never-settled as +inf, the per-sample ratio to the open loop."""
    key = "platform_position_m"
    rows = [
        _row(
            "fb",
            0,
            **{
                f"window.{key}.max": 1e-4,
                f"settle_time_s.{key}": 5.0,
                "reached.platform.reached": True,
                "governor.slowdown": 1.2,
            },
        ),
        _row(
            "fb",
            1,
            **{
                f"window.{key}.max": 4e-3,
                f"settle_time_s.{key}": None,
                "reached.platform.reached": False,
                "governor.slowdown": 1.5,
            },
        ),
        _row("ol", 0, **{f"window.{key}.max": 1e-2}),
        _row("ol", 1, **{f"window.{key}.max": 2e-2}),
        {**_row("fb", 2), "failed": True},
    ]
    planned = {("fb", "kinematic"): 4, ("ol", "kinematic"): 4}
    board = leaderboard.leaderboard(rows, planned, "platform", "ol")["kinematic"]
    fb = board[0]
    assert (fb["finished"], fb["failed"], fb["planned"]) == (3, 1, 4)
    assert fb["reached"] == 0.5
    assert fb["settle_s"]["worst"] == math.inf and fb["settle_s"]["median"] == math.inf
    assert fb["ratio"]["median"] == pytest.approx((1e-4 / 1e-2 + 4e-3 / 2e-2) / 2)
    assert fb["ratio"]["worst"] == pytest.approx(0.2)
    assert fb["slowdown"]["worst"] == 1.5
    assert board[1]["ratio"]["median"] is None  # the open loop has no ratio to itself
    md = leaderboard.markdown({"kinematic": board}, "platform", "ol")
    assert "(5 of 8 runs)" in md and "| 3 of 4 (1 failed) | 50% | never / never |" in md


def test_coupling_effects():
    """The reference row (first platform law) and column (first arm law) are 1; others the ratio."""

    def r(law, arm, plat):
        return _row(
            law, 0, **{"window.arm_max_joint_rad.max": arm, "window.platform_position_m.max": plat}
        )

    laws = ["p0+a0", "p0+a1", "p1+a0", "p1+a1"]
    rows = [
        r("p0+a0", 1e-3, 1e-4),
        r("p0+a1", 2e-3, 3e-4),
        r("p1+a0", 4e-3, 1e-5),
        r("p1+a1", 1e-3, 5e-5),
    ]
    t = coupling.coupling_table(rows, laws, "kinematic")
    p = t["pairs"]
    assert p["p0+a1"]["arm_effect"] == 1.0 and p["p1+a0"]["platform_effect"] == 1.0
    assert p["p1+a0"]["arm_effect"] == pytest.approx(4.0)
    assert p["p1+a1"]["arm_effect"] == pytest.approx(0.5)
    assert p["p0+a1"]["platform_effect"] == pytest.approx(3.0)
    assert p["p1+a1"]["platform_effect"] == pytest.approx(5.0)
    assert t["spread"]["arm_over_platform_laws"]["a0"] == pytest.approx(4.0)
    assert "4 of 4 pairs" in coupling.markdown(t)


def test_coupling_effects_are_over_a_law_that_completed():
    """A first platform law whose every run failed (the coupling's Astolfi tips over) is
    not the reference: the ratios are over the first law with the most completed pairs,
    and the table says which."""
    failed = dict(_row("p0+a0", 0), failed=True)

    def r(law, arm, plat):
        return _row(
            law, 0, **{"window.arm_max_joint_rad.max": arm, "window.platform_position_m.max": plat}
        )

    laws = ["p0+a0", "p0+a1", "p1+a0", "p1+a1", "p2+a0", "p2+a1"]
    rows = [failed, dict(_row("p0+a1", 0), failed=True), r("p1+a0", 4e-3, 1e-5),
            r("p1+a1", 1e-3, 5e-5), r("p2+a0", 2e-3, 2e-5), r("p2+a1", 3e-3, 1e-4)]  # fmt: skip
    t = coupling.coupling_table(rows, laws, "kinematic")
    assert (t["platform_reference"], t["arm_reference"]) == ("p1", "a0")
    p = t["pairs"]
    assert p["p1+a1"]["arm_effect"] == 1.0
    assert p["p2+a0"]["arm_effect"] == pytest.approx(0.5)
    assert p["p2+a1"]["arm_effect"] == pytest.approx(3.0)
    assert p["p0+a1"]["arm_effect"] is None
    assert "over its value with `p1`" in coupling.markdown(t)


def _short(plan, seconds):
    """The plan's kinematic runs of sample 0, every law, ``seconds`` long (window: the last
    half): each law's code path, cheaply."""
    over = {"duration": seconds, "window.start_s": seconds / 2}
    scenarios = {k: sc.with_overrides(over) for k, sc in plan.scenarios.items()}
    runs = [r for r in plan.runs if r.sample == 0 and r.plant == "kinematic"]
    study = plan.study.model_copy(update={"duration": None})
    return dataclasses.replace(plan, study=study, scenarios=scenarios, runs=runs)


# Zhang-Hirschorn warns that its gain condition fails beyond M = 1.249 (the study runs it
# anyway, allow_gain_violation): a warning, not an error, as in `nhmm study run`
@pytest.mark.filterwarnings("ignore::nhmm.errors.NhmmWarning")
@pytest.mark.parametrize("name", ["controllers_platform", "controllers_arm"])
def test_same_table_with_one_and_two_workers(tmp_path, name):
    """Every law of the study, one start each: the table but its wall columns is the same
    for 1 and 2 workers (a run depends on its scenario only, never on its worker)."""
    plan = _short(load_study(STUDIES / f"{name}.toml"), 0.3)
    tables = []
    for w in (1, 2):
        execute(plan, tmp_path / f"w{w}", workers=w, progress=False)
        t = pq.read_table(tmp_path / f"w{w}" / "results.parquet")
        tables.append(t.drop([c for c in WALL_COLUMNS if c in t.column_names]).to_pylist())
    assert len(tables[0]) == len(plan.scenarios)
    assert json.dumps(tables[0], sort_keys=True) == json.dumps(tables[1], sort_keys=True)
    assert not [(r["law"], r["message"]) for r in tables[0] if r["failed"]]


@pytest.mark.filterwarnings("ignore::nhmm.errors.NhmmWarning")
def test_the_coupling_table_is_the_same_with_one_and_two_workers(tmp_path):
    """The coupling study on mujoco (the full robot, governed): its first four pairs,
    0.05 s each, give the same table but its wall columns on 1 and 2 workers."""
    plan = load_study(STUDIES / "controllers_coupling.toml")
    over = {"duration": 0.05, "window.start_s": 0.0}
    scenarios = {k: sc.with_overrides(over) for k, sc in plan.scenarios.items()}
    study = plan.study.model_copy(update={"duration": None})
    plan = dataclasses.replace(plan, study=study, scenarios=scenarios, runs=plan.runs[:4])
    tables = []
    for w in (1, 2):
        execute(plan, tmp_path / f"w{w}", workers=w, progress=False)
        t = pq.read_table(tmp_path / f"w{w}" / "results.parquet")
        tables.append(t.drop([c for c in WALL_COLUMNS if c in t.column_names]).to_pylist())
    assert len(tables[0]) == 4 and not [r for r in tables[0] if r["failed"]]
    assert json.dumps(tables[0], sort_keys=True) == json.dumps(tables[1], sort_keys=True)


@pytest.mark.filterwarnings("ignore::nhmm.errors.NhmmWarning")
def test_report_and_page_of_a_partial_study(tmp_path):
    """A study under way: the report and the docs page say n of N, and draw the median
    start's paths once they are recorded."""
    from nhmm.study.docs_page import write_page

    plan = _short(load_study(STUDIES / "controllers_platform.toml"), 0.3)
    plan = dataclasses.replace(plan, runs=plan.runs[:3])  # astolfi, sinusoidal, samson
    out = tmp_path / "out"
    execute(plan, out, workers=1, progress=False, limit=2)
    page = write_page([out], tmp_path / "docs" / "leaderboards.md")
    text = page.read_text()
    assert "**2 of 3 runs finished**" in text
    assert "#### kinematic (2 of 3 runs)" in text
    assert "| samson | kinematic | 0 | 1 |" in text  # the cost table lists the unfinished cell
    assert (tmp_path / "docs" / "img" / "leaderboards" / "controllers_platform").is_dir()


def test_median_start_is_the_median_task():
    """The paths figure's start: as many of the 100 ring starts lie nearer the target as
    farther (49 and 50: the lower median of an even count)."""
    from nhmm.study.paths import median_sample

    plan = load_study(STUDIES / "controllers_platform.toml")
    listing = {"runs": [{"sample": r.sample, "params": r.params} for r in plan.runs]}
    s = median_sample(listing)
    d = {r.sample: math.hypot(*r.params["platform.start"][:2]) for r in plan.runs}
    assert sum(v < d[s] for v in d.values()) == 49
    assert sum(v > d[s] for v in d.values()) == 50


@pytest.mark.filterwarnings("ignore::nhmm.errors.NhmmWarning")
def test_arm_paths_of_a_study_that_keeps_its_scenarios_target(tmp_path):
    """The coupling study does not vary the arm's target: the paths figure takes it from
    the run's scenario, so the drawn error starts at max |θ(0) − θ*| of that scenario."""
    import numpy as np

    from nhmm.plots import figure_style
    from nhmm.study.paths import paths_figure, record_paths

    plan = load_study(STUDIES / "controllers_coupling.toml")
    over = {"duration": 0.05, "window.start_s": 0.0}
    scenarios = {k: sc.with_overrides(over) for k, sc in plan.scenarios.items()}
    study = plan.study.model_copy(update={"duration": None})
    plan = dataclasses.replace(plan, study=study, scenarios=scenarios, runs=plan.runs[:1])
    out = tmp_path / "out"
    execute(plan, out, workers=1, progress=False)
    assert len(record_paths(out)) == 1
    fig = paths_figure(out, "arm", figure_style("screen"))
    (line,) = fig.axes[0].get_lines()
    arm = plan.scenario_of(plan.runs[0]).arm
    start = np.radians(arm.start_deg)
    want = np.max(np.abs(start - np.radians(arm.target_deg)))
    assert want > 0.1  # a start away from the target, so a wrong target would show
    assert line.get_ydata()[0] == pytest.approx(want, rel=1e-12)
