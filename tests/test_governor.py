"""The governor (nhmm.control.governor): a re-timing that keeps the path, and keeps the
mujoco plant's torques and contact forces inside their margins."""

import json
import math

import mcap.reader
import numpy as np
import pytest
from scipy.integrate import cumulative_simpson
from scipy.interpolate import CubicSpline

from conftest import SCENARIOS, base_scenario
from nhmm.control.governor import choose_rate
from nhmm.errors import ScenarioError
from nhmm.metrics import path_deviation, summarize
from nhmm.run import simulate
from nhmm.scenario import load_scenario, parse_scenario

ASTOLFI_7_2 = SCENARIOS / "paper_7_2_platform_astolfi.toml"


def arc_length(res) -> np.ndarray:
    """∫|v| dt along a run (Simpson on the logged speed)."""
    return cumulative_simpson(np.abs(res.zeta[:, 0]), x=res.t, initial=0.0)


def test_constant_lambda_traces_the_same_path():
    r"""dq/ds = G ζr(s, q) whatever λ: the λ = 0.3 run is the λ = 1 run on the clock
    s = 0.3 t (module doc). Compared by arc length at dt = 1e-4: Simpson's error at the
    cusp (|v| has a kink there) is O(a h²) ≈ 1e-9 m·(a / 1 m s⁻²) at h = 1e-4 s, and RK4's
    O(h⁴) far below; measured 2.8e-10 m. At the same s the two runs agree to RK4's error
    (measured 3.6e-12 m at dt = 1e-3, same dt for both)."""
    sc = load_scenario(ASTOLFI_7_2).with_overrides(
        {"integration.dt": 1e-4, "integration.log_dt": 1e-4}
    )
    T, lam = 3.0, 0.3  # the path's one turn is at t = 1.58 s
    a = simulate(sc, duration=T, progress=False)
    b = simulate(
        sc.with_overrides({"governor.lambda_fixed": lam}), duration=T / lam, progress=False
    )
    assert a.completed and b.completed
    assert b.governor is not None and np.all(b.governor[:, 0] == lam)
    la, lb = arc_length(a), arc_length(b)
    moving = np.concatenate([[True], np.diff(la) > 0])
    at_length = CubicSpline(la[moving], a.q[moving, :2])
    inside = lb <= la[-1]
    gap = np.hypot(*(at_length(lb[inside]) - b.q[inside, :2]).T)
    assert gap.max() <= 1e-9
    # by the law's clock: b at t is a at s = λ t
    at_clock = CubicSpline(a.t, a.q[:, :3])(b.governor[:, 1])
    assert np.max(np.abs(at_clock - b.q[:, :3])) <= 1e-9
    s = summarize(b)
    assert s["turns"] == summarize(a)["turns"]
    assert s["governor"]["mode"] == "fixed"
    assert s["governor"]["slowdown"] == pytest.approx(1 / lam, rel=1e-9)


def test_choose_rate_takes_the_limit_nearest_the_target():
    def excess(x):  # convex, feasible on [-1, 0.5]
        return max(x - 0.5, -1.0 - x)

    assert choose_rate(-3.0, 2.0, excess) == pytest.approx(0.5, abs=1e-7)
    assert choose_rate(-3.0, 2.0, excess, target=0.1) == 0.1
    assert choose_rate(-3.0, 2.0, excess, target=-2.5) == pytest.approx(-1.0, abs=1e-7)
    # nothing fits: the least violation
    assert choose_rate(-3.0, 2.0, lambda x: 1.0 + (x - 0.7) ** 2) == pytest.approx(0.7, abs=1e-6)


def test_path_deviation_is_the_distance_to_the_polyline():
    th = np.linspace(0, np.pi / 2, 40)
    ring = np.column_stack([np.cos(th), np.sin(th)])
    ref = np.vstack([np.repeat(ring[:1], 5, axis=0), ring])  # a standstill first
    pts = 1.001 * ring[::3]  # 1 mm outside the vertices
    assert path_deviation(pts, ref) == pytest.approx(1e-3, rel=1e-6)
    mid = 0.5 * (ring[10] + ring[11])  # on a chord: no distance at all
    assert path_deviation(mid[None, :], ref) <= 1e-12


@pytest.mark.parametrize(
    ("over", "match"),
    [
        ({"plant": "kinematic", "governor": {"enabled": True}}, "mujoco plant"),
        ({"governor": {"enabled": True, "lambda_fixed": 0.5}}, "lambda_fixed"),
        ({"governor": {"lambda_fixed": 0.0}}, "governor.lambda_fixed"),
        ({"governor": {"friction_margin": 1.5}}, "governor.friction_margin"),
        ({"governor": {"lambda_start": 0.0}}, "governor.lambda_start"),
        (
            {"plant": "mujoco", "governor": {"lambda_min": 0.5, "lambda_start": 0.2}},
            r"lambda_start = 0.2: allowed \[lambda_min, 1\]",
        ),
    ],
)
def test_bad_governor_keys_are_refused(over, match):
    with pytest.raises(ScenarioError, match=match):
        sc = parse_scenario(base_scenario(**over), "unit.toml")
        simulate(sc, duration=0.01, progress=False)


def astolfi_on_mujoco(duration: float, **over):
    sc = load_scenario(ASTOLFI_7_2).with_overrides(over)
    return simulate(sc, plant="mujoco", duration=duration, progress=False)


def test_governor_keeps_the_margins_where_the_paper_gains_slide():
    """The paper's 7.2 Astolfi run asks 13 m/s² of a floor that gives 8: ungoverned, a
    wheel slides (friction use 1) within the first second; governed, every control step
    keeps |τ| <= 0.95 × 30 N m and friction use <= 0.8 (+ the search's 1e-3 tolerance)."""
    free = astolfi_on_mujoco(1.0, **{"governor.enabled": False})
    assert free.extra["slip"]["wheel_friction_use_max"] >= 0.99
    assert "governor" not in free.extra
    gov = astolfi_on_mujoco(1.0)
    assert gov.completed
    slip = gov.extra["slip"]
    assert slip["wheel_friction_use_max"] <= 0.8 * (1 + 1e-3) + 1e-9
    assert np.max(np.abs(gov.torque)) <= 0.95 * 30.0 * (1 + 1e-9)
    g = gov.extra["governor"]
    assert g["mode"] == "limits"
    assert 0.0 < g["lambda_min"] < 1.0  # it did slow the law down
    assert gov.governor is not None
    lam = gov.governor[:, 0]
    assert np.all((lam > 0) & (lam <= 1.0)) and lam.min() == pytest.approx(g["lambda_min"])
    # the law's clock is ∫λ dt
    clock = np.concatenate([[0.0], np.cumsum(0.5 * (lam[1:] + lam[:-1]) * np.diff(gov.t))])
    assert np.max(np.abs(clock - gov.governor[:, 1])) <= 1e-9


def test_lambda_is_recorded(tmp_path):
    from nhmm.outputs import run_to_folder

    run = run_to_folder(ASTOLFI_7_2, plant="mujoco", duration=0.3, out_dir=tmp_path / "r")
    assert run.summary["governor"]["mode"] == "limits"
    with open(tmp_path / "r" / "run.mcap", "rb") as fh:
        msgs = [
            json.loads(m.data)
            for _, ch, m in mcap.reader.make_reader(fh).iter_messages(topics=["/governor"])
        ]
    assert len(msgs) >= 30
    assert all(0 < m["lambda"] <= 1 and math.isfinite(m["clock_s"]) for m in msgs)
    from rerun.chunk import RrdReader

    lam = []
    for ch in RrdReader(tmp_path / "r" / "run.rrd").store().stream():
        if ch.entity_path == "/signals/governor/lambda":
            lam += [x[0] for x in ch.to_record_batch().column("Scalars:scalars").to_pylist()]
    assert len(lam) == len(msgs)
    assert lam == pytest.approx([m["lambda"] for m in sorted(msgs, key=lambda m: m["t"])])


def test_a_plan_runs_on_the_governor_clock():
    """An NCS plan is a function of its clock: with λ = 0.5 the paper's 7.1 arm plan (T = 10 s)
    ends at t = 20 s, on the target it reaches at 10 s with λ = 1."""
    data = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml").model_dump(
        mode="python", exclude_none=True
    )
    data.pop("platform")
    sc = parse_scenario(data, "arm only")
    a = simulate(sc, duration=10.0, progress=False)
    b = simulate(sc.with_overrides({"governor.lambda_fixed": 0.5}), duration=20.0, progress=False)
    assert b.governor is not None and b.governor[-1, 1] == pytest.approx(10.0, abs=1e-9)
    assert np.max(np.abs(a.q[-1] - b.q[-1])) <= 1e-9
    assert summarize(b)["errors"]["arm_max_joint_rad"] < 1e-3


def test_a_governed_run_s_law_events_are_put_on_the_run_s_clock():
    """A law's event at clock s is reported at the run time t where the logged clock passes
    s (linear between logged instants; s is nondecreasing); ungoverned: as it is."""
    from nhmm.run_plan import run_clock_events

    t = np.array([0.0, 1.0, 2.0, 3.0])
    s = np.array([0.0, 0.5, 1.5, 2.5])  # λ = 0.5, then 1
    ev = {"arm": {"correction_start_s": [0.25, 1.0, 2.5]}}
    assert run_clock_events(ev, t, s) == {"arm": {"correction_start_s": [0.5, 1.5, 3.0]}}
    assert run_clock_events(ev, t, None) == ev


def test_the_arm_alone_on_the_clock_keeps_the_platform_s_time():
    r"""``parts = ("arm",)``: the platform's command is its law at the run's time t, the arm's
    λ ζr at the clock s (module doc, one part on the clock); the derivative the plant is
    given, ζ̇_g = ζ̇f + λ̇ ζr + λ(λ ∂_sζr + ∂_qζr G ζ), is d/dt of ζ_g(t, q(t)) along
    q̇ = G(q) ζ. Checked against a central difference of step h = 1e-5 s: its error is
    O(h² ζ⃛) ≈ 1e-10 × (the third derivatives, O(100) here), so 1e-6 is far above it and
    far below a missing term (λ̇ ζr alone is 0.3 × O(1))."""
    from nhmm.control.governor import GovernedController
    from nhmm.controllers import build_controller, initial_q
    from nhmm.kinematics.ncs_arm import GearRatios
    from nhmm.kinematics.robot import qdot
    from nhmm.state import ARM_ZETA, PLATFORM_ZETA

    sc = load_scenario(SCENARIOS / "lit_7_1_arm_homogeneous.toml")
    inner = build_controller(sc, "kinematic")
    gov = GovernedController.around(inner, lam=0.6, parts=("arm",))
    gov.clock.t0, gov.clock.s0, gov.clock.lam0, gov.clock.lam_dot = 1.0, 0.7, 0.6, 0.3
    t, q = 1.3, initial_q(sc) + 0.05
    s, lam = gov.clock.at(t)
    zg = np.array(gov.zeta_ref(t, q))
    zi = np.array(inner.zeta_ref(t, q))
    za = np.array(inner.zeta_ref(s, q))
    assert zg[PLATFORM_ZETA] == pytest.approx(zi[PLATFORM_ZETA], abs=1e-15)
    assert zg[ARM_ZETA] == pytest.approx(lam * za[ARM_ZETA], abs=1e-15)
    ratios = GearRatios(sc.robot.a2, sc.robot.a3)
    zeta = np.array([0.9, 0.15, 0.4, -0.3])  # a motion near, not at, the command
    cmd, cmd_dot = gov.reference(t, q, zeta)
    assert cmd == pytest.approx(zg, abs=1e-15)
    h = 1e-5
    dq = np.array(qdot(q, zeta, ratios))
    fd = (np.array(gov.zeta_ref(t + h, q + h * dq)) - np.array(gov.zeta_ref(t - h, q - h * dq))) / (
        2 * h
    )
    assert np.max(np.abs(cmd_dot - fd)) <= 1e-6
    assert gov.time_to_jump(t, q) == math.inf  # the circle's time is not braked for
