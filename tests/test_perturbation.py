"""[perturbation]: the simulated robot off the controllers' model, changing the compiled
model as stated and nothing else."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nhmm.api import load_scenario
from nhmm.errors import NhmmError, ScenarioError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts, build_model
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
    p = MujocoPlant(NOMINAL, Parts.ARM, train_stiffness=stiffness)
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
    assert s["perturbation"] == {"a2": 1.0, "a3": 1.0, "train_stiffness": 0.5}
