"""The mujoco plant: G against MuJoCo's constraint Jacobians, gears, rolling, slip."""

import mujoco
import numpy as np
import pytest

from conftest import random_config
from nhmm.errors import SimulationError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.state import Q

RATIOS = GearRatios(0.8, 1.3)


class Const:
    """ζr constant after a 0.3 s ramp (t in [0, 0.3] s)."""

    def __init__(self, zeta, ramp=0.3):
        self.zeta, self.ramp = np.asarray(zeta, float), ramp

    def zeta_ref(self, t, q):
        return self.zeta * min(1.0, t / self.ramp)


def random_q(rng):
    return random_config(rng, xy=2, joints=1.2)


@pytest.fixture(scope="module")
def full():
    return MujocoPlant(RATIOS, Parts.BOTH)


@pytest.mark.parametrize("parts", list(Parts), ids=lambda p: p.value)
def test_JG_vanishes_on_every_constraint_row(parts, rng):
    """Every contact and equality row J of the MJCF satisfies |J G| <= 1e-9 |J| |G|."""
    p = MujocoPlant(RATIOS, parts)
    m, d = p.model, p.data
    for _ in range(10):
        p.set_state(random_q(rng), np.zeros(4))
        J = d.efc_J.reshape(d.nefc, m.nv)
        G = p.G()
        assert d.nefc > 0
        scale = np.linalg.norm(J, axis=1)[:, None] * np.linalg.norm(G, axis=0)[None, :]
        assert np.all(np.abs(J @ G) <= 1e-9 * np.maximum(scale, 1e-300))


def test_state_round_trip(full, rng):
    for _ in range(10):
        q, zeta = random_q(rng), rng.uniform(-1, 1, 4)
        full.set_state(q, zeta)
        got = full.read_q()
        assert np.allclose(got[:2], q[:2], atol=1e-12)
        assert np.isclose(np.angle(np.exp(1j * (got[2] - q[2]))), 0, atol=1e-12)
        assert np.allclose(got[3:], q[3:], atol=1e-12)
        assert np.allclose(full.read_zeta(), zeta, atol=1e-12)


def test_Gdot_zeta_by_finite_differences(full, rng):
    """Ġζ = d/ds G(q(s)) ζ along q̇ = G ζ (positions advanced with mj_integratePos)."""
    m, d = full.model, full.data
    for _ in range(5):
        q, zeta = random_q(rng), rng.uniform(-1, 1, 4)
        full.set_state(q, zeta)
        qpos0, qvel0 = d.qpos.copy(), d.qvel.copy()
        gdz = full.Gdot_zeta(zeta)
        h = 1e-6
        Gs = []
        for s in (h, -h):
            d.qpos[:] = qpos0
            mujoco.mj_integratePos(m, d.qpos, qvel0, s)
            mujoco.mj_kinematics(m, d)
            Gs.append(full.G() @ zeta)
        fd = (Gs[0] - Gs[1]) / (2 * h)
        assert np.allclose(gdz, fd, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("theta_deg", [0, 20, 40, 60, 80])
def test_gear_ratios_no_load(theta_deg):
    """Gear 1 alone (its gear trains released), joint 1 held at θ, no gravity:
    ω_cos/ω_in = cos θ and ω_sin/ω_in = −sin θ within 1e-4 (wheel and input radii are equal)."""
    p = MujocoPlant(RATIOS, Parts.ARM)
    p.model.opt.gravity[:] = 0.0
    q = np.zeros(8)
    q[Q.THETA1] = np.radians(theta_deg)
    p.reset(q)
    p.data.eq_active[:] = 0  # no load: the output wheels drive nothing
    ctrl = Const([0, 0, 0, 1.0])
    n, d = p.index, p.data
    for _ in range(300):
        p.step(ctrl, 0.001)
    acc = []
    for _ in range(200):
        p.step(ctrl, 0.001)
        acc.append(
            [d.qvel[n.jv(k)] for k in ("gear1_input_wheel", "gear1_cos_wheel", "gear1_sin_wheel")]
        )
    w_in, w_cos, w_sin = np.mean(acc, axis=0)
    th = d.qpos[n.joint_q[0]]
    assert w_cos / w_in == pytest.approx(np.cos(th), abs=1e-4)
    assert w_sin / w_in == pytest.approx(-np.sin(th), abs=1e-4)


def test_gear_kinematics_under_gravity_and_static_hold():
    """With the arm's own weight: eq. 4 rates within 1e-3 while moving; drift < 1e-3 rad in 10 s."""
    p = MujocoPlant(RATIOS, Parts.ARM)
    q = np.zeros(8)
    q[Q.THETA1 : Q.THETA3 + 1] = np.radians([10, 10, 10])
    p.reset(q)
    d, n = p.data, p.index
    move = Const([0.0, 0.0, 0.05, 0.5])
    errs = []
    for k in range(1500):
        p.step(move, 0.001)
        if k >= 500:
            t1, t2 = d.qpos[n.joint_q[0]], d.qpos[n.joint_q[1]]
            e2 = d.qvel[n.jv("gear1_input_wheel")]
            pred = np.array([RATIOS.a2 * np.sin(t1) * e2, RATIOS.a3 * np.sin(t2) * np.cos(t1) * e2])
            act = d.qvel[[n.joint_v[1], n.joint_v[2]]]
            errs.append(np.abs(act - pred) / abs(e2))
    assert np.max(errs) <= 1e-3
    hold = Const([0.0, 0.0, 0.0, 0.0], ramp=1e-9)
    for _ in range(500):
        p.step(hold, 0.001)
    start = d.qpos[n.joint_q].copy()
    for _ in range(10000):
        p.step(hold, 0.001)
    assert np.max(np.abs(d.qpos[n.joint_q] - start)) < 1e-3


def test_platform_circle_lateral_slip():
    """v = ω = 0.5 on the floor: lateral slip ≤ 1e-3 mm/s RMS (with the J̇v compensation)."""
    p = MujocoPlant(RATIOS, Parts.PLATFORM)
    p.reset(np.zeros(8))
    c = Const([0.5, 0.5, 0, 0], ramp=0.5)
    for _ in range(1000):
        p.step(c, 0.001)
    p.reset_slip()
    for _ in range(4000):
        p.step(c, 0.001)
    s = p.slip.summary()
    assert s["platform_lateral_rms_mps"] <= 1e-6
    assert np.allclose(p.zeta[:2], [0.5, 0.5], atol=1e-3)


def test_full_robot_follows_constant_zeta_with_eq4_rates(full):
    """5 s of constant ζ: θ̇2, θ̇3, φ̇ agree with eq. 4/8 at the measured η within 1e-3 relative."""
    q = np.zeros(8)
    q[Q.THETA1 : Q.THETA3 + 1] = np.radians([-10, -10, -10])
    full.reset(q)
    d, n = full.data, full.index
    c = Const([0.5, 0.2, 0.04, 0.4])
    a2, a3 = RATIOS.a2, RATIOS.a3
    worst = 0.0
    for k in range(5300):
        full.step(c, 0.001)
        if k >= 300:
            t1, t2 = d.qpos[n.joint_q[0]], d.qpos[n.joint_q[1]]
            e2 = d.qvel[n.jv("gear1_input_wheel")]
            pred = e2 * np.array(
                [a2 * np.sin(t1), a3 * np.sin(t2) * np.cos(t1), np.cos(t1) * np.cos(t2)]
            )
            act = d.qvel[[n.joint_v[1], n.joint_v[2], n.jv("gear2_cos_wheel")]]
            worst = max(worst, float(np.max(np.abs(act - pred)) / abs(e2)))
    assert worst <= 1e-3
    # the PI servo tracks ζ; under joint 1's gravity torque, changing at about
    # M g l η1 ≈ 0.3 kg · 9.81 m/s² · 0.25 m · 0.04 rad/s ≈ 0.03 N m/s, its steady rate
    # error is that rate over ki = 20 N m/rad: ≈ 1.5e-3 rad/s; we allow three times that.
    z = full.zeta
    assert np.allclose(z[:2], c.zeta[:2], atol=1e-3)
    assert abs(z[2] - c.zeta[2]) <= 4.5e-3
    assert z[3] == pytest.approx(c.zeta[3], rel=1e-2)


def _hold_torques(p, torques):
    """A control callable for ``_physics_step`` that sets every motor's ctrl."""

    def control():
        for act, u in zip(p.motors.actuators, torques, strict=True):
            p.data.ctrl[act] = u

    return control


def test_wheel_friction_use_is_zero_at_rest_and_one_when_sliding():
    """At rest on a flat floor the wheels need no tangential force (use ≈ 0). A wheel torque
    well above μ N r cannot be transmitted: the wheel slides and its force sits on the
    friction cone, |f_t| = μ f_n (use = 1)."""
    p = MujocoPlant(RATIOS, Parts.PLATFORM)
    p.reset(np.zeros(8))
    for _ in range(200):
        p.advance(_hold_torques(p, [0.0, 0.0]))
    assert p.slip.last["wheel_friction_use"] < 1e-3
    p.reset_slip()
    for _ in range(200):  # 30 N m against about μ N r = 1 * 18 N * 0.1 m = 1.8 N m
        p.advance(_hold_torques(p, [30.0, 30.0]))
    assert abs(p.slip.last["wheel_friction_use"] - 1.0) < 1e-6
    assert p.slip.summary()["wheel_friction_use_max"] <= 1.0 + 1e-6


def test_train_deflection_follows_the_load():
    """The gear trains are soft equalities, so they deflect in proportion to the torque they
    carry: holding the tilted arm against gravity deflects them (> 1e-5 rad; measured
    2.2e-4 at 20 deg); with gravity off they carry nothing and deflect 1000x less."""
    q = np.zeros(8)
    q[Q.THETA1 : Q.THETA3 + 1] = np.radians([20.0, 20.0, 20.0])
    dev = {}
    for gravity in (0.0, 9.81):
        p = MujocoPlant(RATIOS, Parts.ARM)
        p.model.opt.gravity[2] = -gravity
        p.reset(q)
        for _ in range(400):
            p.advance(_hold_torques(p, [0.0, 0.0]))
            p.data.qvel[:] = 0.0  # hold the configuration; the trains carry the load
        dev[gravity] = p.slip.last["train_deflection_rad"]
    assert dev[9.81] > 1e-5
    assert dev[0.0] < 1e-3 * dev[9.81]


def test_diverged_step_stops_with_simulation_error():
    """MuJoCo resets a state whose acceleration is non-finite or huge and goes on; the plant
    stops with SimulationError instead, naming the time of the failed step."""

    p = MujocoPlant(RATIOS, Parts.PLATFORM)
    p.reset(np.zeros(8))
    p.model.actuator_ctrllimited[:] = 0
    p.advance(None)
    with pytest.raises(SimulationError, match=r"from t = 0.0005 s") as info:
        p.advance(_hold_torques(p, [1e9, -1e9]))
    assert p.t == pytest.approx(0.0005)
    assert "acceleration (qacc)" in str(info.value)  # names what MuJoCo found, not "above"


def test_gear_wheel_feedback_differs_from_the_joints_by_the_train_deflection():
    """arm_feedback = "gear_wheels" reads θ2, θ3 before the gear trains; MuJoCo's violation of
    each train equality (θ_j − (−a_j · sin-wheel)) is exactly the difference to the joints."""
    p = MujocoPlant(RATIOS, Parts.ARM, arm_feedback="gear_wheels")
    q = np.zeros(8)
    q[Q.THETA1 : Q.THETA3 + 1] = np.radians([20.0, 20.0, 20.0])
    p.reset(q)
    for _ in range(200):
        p.advance(_hold_torques(p, [0.0, 0.0]))
    m, d = p.model, p.data
    mujoco.mj_forward(m, d)
    violation = {
        m.eq(int(d.efc_id[r])).name.removeprefix(p.index.prefix): d.efc_pos[r] for r in range(d.ne)
    }
    diff = p.read_q() - p.q_feedback
    assert abs(violation["joint2_train"]) > 1e-5  # loaded: a real deflection
    assert diff[Q.THETA2] == pytest.approx(violation["joint2_train"], abs=1e-12)
    assert diff[Q.THETA3] == pytest.approx(violation["joint3_train"], abs=1e-12)
    assert np.all(np.delete(diff, [Q.THETA2, Q.THETA3]) == 0.0)


def test_unknown_arm_feedback_is_refused():
    from nhmm.errors import NhmmError

    with pytest.raises(NhmmError, match="allowed are"):
        MujocoPlant(RATIOS, Parts.ARM, arm_feedback="links")


def test_timestep_option_sets_the_physics_step_and_refuses_above_1ms():
    from nhmm.errors import NhmmError

    p = MujocoPlant(RATIOS, Parts.PLATFORM, timestep=0.001)
    assert p.model.opt.timestep == 0.001
    assert p.substeps(0.001) == 1
    with pytest.raises(
        NhmmError, match=r"timestep 0\.002 s: allowed is 1e-05 <= timestep <= 0\.001"
    ):
        MujocoPlant(RATIOS, Parts.PLATFORM, timestep=0.002)


def test_a_platform_that_tipped_over_stops_the_run():
    """A chassis on its side reads as some θ and v in the platform's chart; the plant stops
    at the first measured step instead of going on from there."""
    p = MujocoPlant(RATIOS, Parts.PLATFORM)
    p.reset(np.zeros(8))
    p.advance(None, measure=True)  # upright: nothing to say
    d = p.data
    a = p.index.root_q
    d.qpos[a + 2] = 0.3
    d.qpos[a + 3 : a + 7] = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]  # rolled 90°
    mujoco.mj_forward(p.model, d)
    with pytest.raises(SimulationError, match="tipped over"):
        p.advance(None, measure=True)
