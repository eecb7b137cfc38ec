"""Exact linearization: starred terms against mj_inverse, e(t) = e(0) exp(-Km t), finite torques."""

import mujoco
import numpy as np
import pytest

from conftest import SCENARIOS, random_config
from nhmm.control.dynamic import ExactLinearization
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants.ideal import IdealPlant
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.run import simulate
from nhmm.scenario import load_scenario
from nhmm.state import Q

RATIOS = GearRatios(0.8, 1.3)


def random_q(rng):
    return random_config(rng, xy=1, joints=0.8)


@pytest.mark.parametrize("parts", list(Parts), ids=lambda p: p.value)
def test_starred_terms_match_mj_inverse(parts, rng):
    """With NoSlip off, mj_inverse at q̈ = G ζ̇ + Ġ ζ gives Gᵀ qfrc_inverse = Q* ζ̇ + C*ζ + D*.

    Constraint forces drop out of Gᵀ(·) because every constraint row has J G = 0, so the
    identity holds to rounding; we allow 1e-9 relative.
    """
    p = MujocoPlant(RATIOS, parts)
    m, d = p.model, p.data
    m.opt.noslip_iterations = 0
    a = p.active
    for _ in range(5):
        zeta = np.zeros(4)
        zeta[a] = rng.uniform(-1, 1, len(a))
        p.set_state(random_q(rng), zeta)
        s = p.starred(zeta)
        zdot = np.zeros(4)
        zdot[a] = rng.uniform(-2, 2, len(a))
        d.qacc[:] = p.G() @ zdot + p.Gdot_zeta(zeta)
        mujoco.mj_inverse(m, d)
        lhs = p.G()[:, a].T @ d.qfrc_inverse
        rhs = s.Q @ zdot[a] + s.CD
        assert np.allclose(lhs, rhs, rtol=1e-9, atol=1e-9 * np.max(np.abs(rhs)))


class ConstRef:
    """ζr constant (smooth, ζ̇r = 0)."""

    def __init__(self, z):
        self.z = np.asarray(z, float)

    def zeta_ref(self, t, q):
        return self.z.copy()

    def reference(self, t, q, zeta=None):
        return self.z.copy(), np.zeros(4)


def test_error_decays_exponentially_on_ideal_plant():
    """e = ζ − ζr obeys ė = −Km e exactly on the reduced dynamics; RK4 with h = 1 ms and
    Km h = 0.2 has a relative error per step ≈ (Km h)^5 / 120 ≈ 2.7e-6, so after 50 steps
    e(t) / (e(0) exp(−Km t)) − 1 stays below 50 · 2.7e-6 ≈ 1.3e-4; we allow 3e-4."""
    Km = 200.0
    p = IdealPlant(RATIOS, Parts.BOTH, ExactLinearization(Km))
    q0 = np.zeros(8)
    q0[Q.THETA1 : Q.THETA3 + 1] = np.radians([-10, 5, 10])
    zr = np.array([0.8, 0.3, 0.2, 0.5])
    p.reset(q0, np.zeros(4))
    ref = ConstRef(zr)
    e0 = p.zeta - zr
    for k in range(1, 51):
        p.step(ref, 0.001)
        e = p.zeta - zr
        expected = e0 * np.exp(-Km * k * 0.001)
        assert np.allclose(e, expected, rtol=3e-4, atol=1e-12)


def test_torque_finite_at_discontinuities():
    """NCS ends at T (ζr jumps to 0), Zhang-Hirschorn switches: τ stays finite and bounded."""
    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    res = simulate(sc, plant="ideal", duration=10.2, progress=False)
    assert res.completed
    assert np.all(np.isfinite(res.torque))
    before, after = res.zeta_ref[res.t < 10.0][-1], res.zeta_ref[res.t >= 10.0][0]
    assert np.max(np.abs(after - before)) > 1e-3  # ζr does jump at T
    assert np.max(np.abs(res.torque)) < 1e3


def _traction_limit_mps2() -> float:
    """μ Σ N_wheel / mass of the platform at rest on the floor (the most the floor can push)."""
    p = MujocoPlant(RATIOS, Parts.PLATFORM)
    p.reset(np.zeros(8))
    m, d = p.model, p.data
    for _ in range(400):
        mujoco.mj_step(m, d)
    f = np.zeros(6)
    push = 0.0
    for i in range(d.ncon):
        if p.index.wheel_mask[d.contact.geom[i]].any():
            mujoco.mj_contactForce(m, d, i, f)
            push += d.contact.friction[i, 0] * f[0]
    return push / float(m.body_subtreemass[p.index.chassis])


def _peak_wheel_accel(res) -> float:
    """Largest |v̇ ± b ω̇| of a kinematic run (b = 0.2 m, the model's half track): the
    tangential acceleration at a wheel."""
    v, w = res.zeta[:, 0], res.zeta[:, 1]
    vd, wd = np.gradient(v, res.t), np.gradient(w, res.t)
    return float(np.max(np.abs(vd) + 0.2 * np.abs(wd)))


def test_7_2_astolfi_exceeds_traction_and_the_slowed_scenario_fits():
    """The paper's gains ask more acceleration than the wheels' friction gives; the bundled
    traction_7_2 scenario (gains x0.4, so accelerations x0.16) asks less (file header)."""
    limit = _traction_limit_mps2()
    paper = simulate(load_scenario(SCENARIOS / "paper_7_2_platform_astolfi.toml"), duration=2.0)
    slow = simulate(
        load_scenario(SCENARIOS / "traction_7_2_platform_astolfi.toml"),
        plant="kinematic",
        duration=2.0,
    )
    assert 7.5 < limit < 8.5  # 2 x 47.7 N / 12 kg = 7.95 m/s^2 (models/unicycle/README.md)
    assert _peak_wheel_accel(paper) > 1.5 * limit  # 13.1 m/s^2
    assert _peak_wheel_accel(slow) == pytest.approx(0.16 * _peak_wheel_accel(paper), rel=1e-3)
    assert _peak_wheel_accel(slow) < 0.8 * limit


def test_traction_7_2_astolfi_on_mujoco_one_turn_no_sliding():
    """Within traction, Astolfi with dynamics on the mujoco plant keeps the paper's one turn
    and reaches the origin; the wheels never reach the friction cone (use < 1)."""
    from nhmm.metrics import summarize

    res = simulate(
        load_scenario(SCENARIOS / "traction_7_2_platform_astolfi.toml"),
        duration=20.0,
        progress=False,
    )
    s = summarize(res)
    assert res.completed
    assert s["turns"]["total"] == 1
    assert s["errors"]["platform_position_m"] < 1e-3
    assert s["slip"]["wheel_friction_use_max"] < 1.0


def test_smooth_ncs_has_no_kick_on_the_ideal_plant():
    """With the quintic clock ζr is continuous, starts at ζ(0) = ζr(0) = 0 and ends at 0, so
    on the ideal plant e = ζ − ζr stays at integration-error level (ė = −Km e, e(0) = 0) and
    the arm ends on the target; the paper's constant timing ends 2.85e-3 rad off (the kick)."""
    data = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml").model_dump()
    data["platform"] = None
    data["arm"]["controller"]["timing"] = "smooth"
    from nhmm.scenario import parse_scenario

    res = simulate(parse_scenario(data), plant="ideal", duration=11.0, progress=False)
    err = np.abs(res.q[-1, Q.THETA1 : Q.THETA3 + 1] - np.radians(10.0))
    assert res.completed
    assert np.max(err) < 1e-6
    assert np.max(np.abs(res.zeta[:, 2:] - res.zeta_ref[:, 2:])) < 1e-6
