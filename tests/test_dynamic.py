"""Exact linearization: starred terms against mj_inverse, e(t) = e(0) exp(-Km t), finite torques."""

import mujoco
import numpy as np
import pytest

from conftest import SCENARIOS, random_config
from nhmm.control.dynamic import ExactLinearization
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants.ideal import IdealPlant
from nhmm.plants.mujoco_plant import MujocoPlant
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
    assert res.status == "ok"
    assert np.all(np.isfinite(res.torque))
    before, after = res.zeta_ref[res.t < 10.0][-1], res.zeta_ref[res.t >= 10.0][0]
    assert np.max(np.abs(after - before)) > 1e-3  # ζr does jump at T
    assert np.max(np.abs(res.torque)) < 1e3
