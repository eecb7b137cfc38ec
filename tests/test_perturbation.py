"""[perturbation]: the simulated robot off the controllers' model, changing the compiled
model as stated and nothing else."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nhmm.api import load_scenario
from nhmm.errors import NhmmError, ScenarioError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import ModelScales, Parts, build_model
from nhmm.plants import make_plant, plant_ratios
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.run import simulate
from nhmm.state import Q

NOMINAL = GearRatios(1.0, 1.0)


def _trains(m: mujoco.MjModel) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return {m.eq(i).name: (m.eq_data[i].copy(), m.eq_solref[i].copy()) for i in range(m.neq)}


def test_defaults_give_the_model_unchanged():
    sc = load_scenario("feedback_7_1_arm")
    assert sc.perturbation.is_nominal
    a = make_plant("mujoco", sc).robot.xml
    assert a == build_model(Parts.BOTH, NOMINAL).xml


def test_ratios_and_stiffness_change_the_trains_as_stated():
    """a2, a3 of the plant set the polycoef slopes −a2, 1, −a3; train_stiffness s scales the
    solref time constant by 1/sqrt(s) with the damping ratio kept, so MuJoCo's compiled
    stiffness k (efc_KBIP[0]) is s times the nominal and its damping b sqrt(s) times."""
    sc = load_scenario("feedback_7_1_arm").with_overrides(
        {"perturbation.a2": 1.01, "perturbation.a3": 0.98, "perturbation.train_stiffness": 0.5}
    )
    assert plant_ratios(sc) == GearRatios(1.01, 0.98)
    p, ref = make_plant("mujoco", sc), MujocoPlant(NOMINAL)
    got, nom = _trains(p.model), _trains(ref.model)
    assert got.keys() == nom.keys()
    slopes = {"joint2_train": -1.01, "gear2_input_train": 1.0, "joint3_train": -0.98}
    for name, (data, solref) in got.items():
        assert data[1] == pytest.approx(slopes[name.split("/")[-1]], abs=0)
        assert solref[0] == pytest.approx(nom[name][1][0] / np.sqrt(0.5), rel=1e-12)
        assert solref[1] == nom[name][1][1]
    kbip = {}
    for plant in (p, ref):
        mujoco.mj_forward(plant.model, plant.data)
        kbip[plant is p] = plant.data.efc_KBIP[: plant.data.ne].copy()
    assert np.allclose(kbip[True][:, 0], 0.5 * kbip[False][:, 0], rtol=1e-9)
    assert np.allclose(kbip[True][:, 1], np.sqrt(0.5) * kbip[False][:, 1], rtol=1e-9)
    # the controllers keep [robot]'s ratios
    from nhmm.controllers import build_controller

    assert build_controller(sc).arm.corrector.ratios == NOMINAL


def _held_deflection(stiffness: float) -> float:
    q = np.zeros(8)
    q[Q.THETA1 : Q.THETA3 + 1] = np.radians([20.0, 20.0, 20.0])
    p = MujocoPlant(NOMINAL, Parts.ARM, scales=ModelScales(train_stiffness=stiffness))
    p.reset(q)

    def hold() -> None:
        p.data.ctrl[:] = 0.0

    for _ in range(2000):
        p.advance(hold)
        p.data.qvel[:] = 0.0
    m, d = p.model, p.data
    mujoco.mj_forward(m, d)
    rows = {m.eq(int(d.efc_id[r])).name: d.efc_pos[r] for r in range(d.ne)}
    return abs(rows["joint2_train"])


def test_half_as_stiff_trains_deflect_more_under_the_same_load():
    """Held against gravity, a train carries the same torque f either way, and MuJoCo's
    static violation solves r d(r)²/(1 − d(r)) = A f / k (aref = −k d r = R f). With k
    halved and the impedance d(r) rising with |r| (solimp 0.99 → 0.9999), r grows by a
    factor in (1, 2]: exactly 2 for a constant impedance (measured 1.67)."""
    r1, r2 = _held_deflection(1.0), _held_deflection(0.5)
    assert r1 > 1e-5
    assert 1.0 < r2 / r1 <= 2.0


def test_the_kinematic_plant_integrates_with_the_plant_ratios():
    """With the plant's a2 1 % off, the open-loop NCS plan (built on [robot]'s a2) misses:
    the kinematic plant moves θ2 at a2·sin θ1·η2 of the plant."""
    sc = load_scenario("paper_7_1_arm_ncs")
    nominal = simulate(sc, plant="kinematic", progress=False)
    off = simulate(sc.with_overrides({"perturbation.a2": 1.01}), plant="kinematic", progress=False)
    e = np.radians(10.0)
    assert abs(nominal.q[-1, Q.THETA2] - e) < 1e-6
    assert abs(off.q[-1, Q.THETA2] - e) > 1e-3


def test_too_stiff_for_the_timestep_is_refused_naming_the_key():
    sc = load_scenario("feedback_7_1_arm").with_overrides(
        {"perturbation.train_stiffness": 4.0, "mujoco.timestep": 0.001}
    )
    with pytest.raises(NhmmError, match=r"perturbation.train_stiffness = 4.0.*allowed is"):
        make_plant("mujoco", sc)


def test_out_of_range_values_are_refused():
    sc = load_scenario("feedback_7_1_arm")
    with pytest.raises(ScenarioError, match=r"perturbation\.train_stiffness"):
        sc.with_overrides({"perturbation.train_stiffness": 0.0})
    with pytest.raises(ScenarioError, match=r"perturbation\.a2"):
        sc.with_overrides({"perturbation.a2": "1.01"})


def test_summary_says_what_the_plant_applied():
    sc = load_scenario("feedback_7_1_arm").with_overrides(
        {"perturbation.train_stiffness": 0.5, "duration": 0.01}
    )
    from nhmm.metrics import summarize

    s = summarize(simulate(sc, plant="kinematic", progress=False))
    assert s["perturbation"]["not_applied"] == ["train_stiffness"]
    s = summarize(simulate(sc, plant="mujoco", progress=False))
    assert s["perturbation"]["train_stiffness"] == 0.5 and "not_applied" not in s["perturbation"]
    assert s["perturbation"]["a2"] == 1.0 and s["perturbation"]["link_mass"] == 1.0


def test_masses_frictions_and_torque_limits_change_the_compiled_model_as_stated():
    """link_mass / chassis_mass scale those bodies' mass and inertia (the same shape), inertia
    their inertia once more;
    floor_friction sets μ of the floor and both wheels (MuJoCo takes the larger of a
    contact's two geoms), gear_friction μ of every ball–wheel pair; torque_limit scales
    every motor's range. The default scales give the nominal XML exactly."""
    nominal = build_model(Parts.BOTH, NOMINAL)
    assert build_model(Parts.BOTH, NOMINAL, ModelScales()).xml == nominal.xml
    sc = ModelScales(
        link_mass=1.1,
        chassis_mass=0.9,
        inertia=1.5,
        floor_friction=0.6,
        gear_friction=1.2,
        torque_limit=0.5,
    )
    got, ref = build_model(Parts.BOTH, NOMINAL, sc).model, nominal.model

    def body(m, name):
        return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)

    for name, scale in [("ncs_arm/link1", 1.1), ("ncs_arm/link3", 1.1), ("chassis", 0.9)]:
        b, c = body(got, name), body(ref, name)
        assert got.body_mass[b] == pytest.approx(scale * ref.body_mass[c], rel=1e-12)
        assert np.allclose(got.body_inertia[b], 1.5 * scale * ref.body_inertia[c], rtol=1e-12)
    assert (
        got.body_mass[body(got, "ncs_arm/gear1_ball")]
        == ref.body_mass[body(ref, "ncs_arm/gear1_ball")]
    )
    for name in ("floor", "left_wheel", "right_wheel"):
        g = mujoco.mj_name2id(got, mujoco.mjtObj.mjOBJ_GEOM, name)
        assert got.geom_friction[g, 0] == 0.6
        assert np.array_equal(got.geom_friction[g, 1:], ref.geom_friction[g, 1:])
    assert got.npair == ref.npair == 6
    assert np.all(got.pair_friction[:, :2] == 1.2)
    assert np.array_equal(got.pair_friction[:, 2:], ref.pair_friction[:, 2:])
    assert np.allclose(got.actuator_ctrlrange, 0.5 * ref.actuator_ctrlrange, rtol=1e-12)


def test_encoder_noise_has_its_standard_deviation_and_one_draw_per_step():
    """The arm's readings differ from the state by N(0, σ²) draws: over N = 600 control steps ×
    5 encoders the sample standard deviation is within 5 standard errors (σ/sqrt(2·3000))
    of σ; within a step every read gives the same reading; the platform pose is exact."""
    from nhmm.plants.mujoco.sensing import ENCODERS

    sigma = 1e-4
    sc = load_scenario("feedback_7_1_arm").with_overrides(
        {"perturbation.encoder_noise": sigma, "perturbation.noise_seed": 7}
    )
    p = make_plant("mujoco", sc)
    from nhmm.controllers import build_controller, initial_q

    ctrl = build_controller(sc)
    q0 = initial_q(sc)
    p.reset(q0, ctrl.reference(0.0, q0)[0])
    diffs = []
    for _ in range(600):
        a, b = p.q_feedback, p.q_feedback
        assert np.array_equal(a, b)
        diffs.append((a - p.read_q())[list(ENCODERS)])
        assert np.array_equal(a[:3], p.read_q()[:3])
        p.step(ctrl, sc.integration.dt)
    d = np.concatenate(diffs)
    assert abs(np.std(d) - sigma) < 5 * sigma / np.sqrt(2 * d.size)
    assert abs(np.mean(d)) < 5 * sigma / np.sqrt(d.size)


def test_encoder_quantization_and_command_delay():
    from nhmm.plants.mujoco.sensing import Sensing

    s = Sensing(step=1e-3)
    q = np.linspace(0.01, 0.08, 8)
    r = s.read(0.0, q, True)
    idx = [Q.THETA1, Q.THETA2, Q.THETA3, Q.PHI, Q.RHO]
    assert np.allclose(r[idx] / 1e-3, np.round(r[idx] / 1e-3), atol=1e-9)
    assert np.max(np.abs(r - q)) <= 0.5e-3 + 1e-15
    d = Sensing(delay=2)
    out = [d.command(np.array([float(k)])) for k in range(5)]
    assert [float(o[0]) for o in out] == [0.0, 0.0, 0.0, 1.0, 2.0]


def test_the_mujoco_plant_applies_every_perturbation_key():
    from nhmm.plants import APPLIES
    from nhmm.scenario import PerturbationConfig

    assert set(PerturbationConfig.model_fields) == APPLIES["mujoco"]
    assert APPLIES["kinematic"] < APPLIES["ideal"] < APPLIES["mujoco"]


def test_wheel_radius_scales_the_wheels_and_keeps_the_casters_on_the_floor():
    """wheel_radius s: the drive wheels' radius (collision and visual) × s, the casters moved
    to the wheels' bottom, and the plant's settled chassis height (axle over the floor) is
    the new radius less half a contact penetration (< 1 mm, the solimp width)."""
    sc = load_scenario("traction_7_2_platform_astolfi").with_overrides(
        {"perturbation.wheel_radius": 1.2}
    )
    p, ref = (
        make_plant("mujoco", sc),
        make_plant("mujoco", load_scenario("traction_7_2_platform_astolfi")),
    )
    m = p.model
    assert m.geom("left_wheel").size[0] == pytest.approx(0.12, rel=1e-12)
    assert m.geom("front_caster").pos[2] == pytest.approx(0.05 - 0.12, rel=1e-12)
    assert p.index.wheel_radius == pytest.approx(1.2 * ref.index.wheel_radius, rel=1e-12)
    z = p.configuration.settled["z"]
    assert 0.12 - 1e-3 < z < 0.12
    assert ref.configuration.settled["z"] == pytest.approx(z - 0.02, abs=2e-4)


def test_keys_the_ideal_plant_does_not_apply_leave_its_run_unchanged():
    """The ideal plant's reduced dynamics use M, the bias forces and G only: train
    stiffness, torque limits and friction (listed in not_applied) change nothing (to
    rounding: the recompiled model, 4e-19 rad measured)."""
    sc = load_scenario("feedback_7_1_arm").with_overrides({"duration": 0.3})
    off = sc.with_overrides(
        {
            "perturbation.train_stiffness": 0.5,
            "perturbation.torque_limit": 0.1,
            "perturbation.gear_friction": 0.3,
        }
    )
    a, b = simulate(sc, plant="ideal", progress=False), simulate(off, plant="ideal", progress=False)
    assert np.max(np.abs(a.q - b.q)) < 1e-15
    from nhmm.metrics import summarize

    assert summarize(b)["perturbation"]["not_applied"] == [
        "gear_friction",
        "torque_limit",
        "train_stiffness",
    ]
