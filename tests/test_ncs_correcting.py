"""Correcting NCS plans (nhmm.control.ncs_correcting): exact on the chained system, deadbeat
on the kinematic arm, and on mujoco a short run moves far towards the target."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.control.ncs_correcting import CorrectingNCS, Correction, Corrector, correction
from nhmm.kinematics.ncs_arm import GearRatios, chained_from_joint
from nhmm.kinematics.robot import qdot
from nhmm.metrics import summarize
from nhmm.run import simulate
from nhmm.scenario import load_scenario

RATIOS = GearRatios(1.0, 1.0)
TARGET = tuple(np.radians([10.0, 10.0, 10.0]).tolist())


def chained_rk4(z0, plan: Correction, n: int = 4000) -> np.ndarray:
    """The chained system ż = (u1, u2, z2 u1, z3 u1) under the plan's inputs (fine RK4)."""

    def f(t, z):
        (u1, u2), _ = plan.inputs(t)
        return np.array([u1, u2, z[1] * u1, z[2] * u1])

    z, h = np.array(z0, dtype=float), plan.T / n
    for k in range(n):
        t = k * h
        k1 = f(t, z)
        k2 = f(t + h / 2, z + h / 2 * k1)
        k3 = f(t + h / 2, z + h / 2 * k2)
        k4 = f(t + h, z + h * k3)
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return z


@pytest.mark.parametrize("err", [(1e-3, -2e-3, 5e-4), (-1e-5, 1.5e-5, 0.0), (0.0, 0.0, 2e-4)])
def test_a_correction_lands_exactly_on_the_aim(err):
    """The segments' effect (module doc) is exact for the chained system: integrating it
    reaches (z2*, z3*, z4*) to RK4 accuracy, and Correction.end says so."""
    star = chained_from_joint((*TARGET, 0.0), RATIOS)
    z0 = [1.3, star[1] - err[0], star[2] - err[1], star[3] - err[2]]
    plan = correction(z0, star, 0.5, 0.3)
    end = chained_rk4(z0, plan)
    assert np.allclose(end[1:], star[1:], rtol=0, atol=1e-10)
    assert np.allclose(plan.end(z0)[1:], star[1:], rtol=0, atol=1e-13)
    (u, _), (u_end, _) = plan.inputs(0.0), plan.inputs(plan.T)
    assert u == (0.0, 0.0) and u_end == (0.0, 0.0)  # ζr starts and ends at rest


def test_one_correction_is_deadbeat_on_the_kinematic_arm():
    """Its derivation gives convergence in one correction: from θ* + (1e-3, −1e-3, 2e-3) rad
    the arm (q̇ = G(q) ζr, fine RK4) ends within 1e-8 rad after one T_correct."""
    law = CorrectingNCS((-0.17, -0.17, -0.17, 0.0), 2.0, 10.0, Corrector(RATIOS, TARGET, ki=0.0))
    q = np.zeros(8)
    q[3:6] = np.array(TARGET) + np.array([1e-3, -1e-3, 2e-3])
    q[6] = 2.0
    assert law.at_step(10.0, q[3:7])
    h, t = 1e-4, 10.0
    for _ in range(round(law.corrector.T_correct / h)):

        def f(tt, qq):
            return np.array(qdot(qq, [0.0, 0.0, *law.zeta_ref(tt, qq[3:7])], RATIOS))

        k1 = f(t, q)
        k2 = f(t + h / 2, q + h / 2 * k1)
        k3 = f(t + h / 2, q + h / 2 * k2)
        k4 = f(t + h, q + h * k3)
        q, t = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
    assert np.max(np.abs(q[3:6] - TARGET)) < 1e-8
    assert law.corrections == 1
    assert law.events() == {"plan_end_s": [10.0], "correction_start_s": [10.0]}


def test_on_mujoco_the_corrections_take_the_error_down():
    """feedback_7_1_arm on mujoco: at the end of the first plan (10 s) the arm is ~1.3e-3 rad
    off, like the smooth open loop; its first 2 s correction lands inside the 1e-5 band
    (measured 1.6e-6 at 12 s; the bound is the worst landing ratio measured at T_correct =
    2 s, 8e-3 of the starting error on five targets, docs/arm_hold.md), so it is the last."""
    sc = load_scenario(SCENARIOS / "feedback_7_1_arm.toml")
    res = simulate(sc, plant="mujoco", duration=12.0, progress=False)
    err = np.max(np.abs(res.q[:, 3:6] - np.array(TARGET)), axis=1)
    at10 = err[np.searchsorted(res.t, 10.0 - 1e-9)]
    assert at10 > 1e-3
    assert err[-1] < sc.arm.controller.tolerance < at10 / 100  # type: ignore[union-attr]
    s = summarize(res)
    assert s["slip"]["gear_friction_use_max"] < 0.9 and s["slip"]["wheel_friction_use_max"] < 0.9
    # the run records when each correction started (summary.json "events", nhmm compare's
    # rug): the first at the plan's end (10 s: the arm is off by more than the band), then
    # one per finished correction, each lasting at least T_correct
    ev = s["events"]["arm"]
    starts = np.array(ev["correction_start_s"])
    assert ev["plan_end_s"] == [10.0] and starts[0] == 10.0
    T_corr = sc.arm.controller.T_correct  # type: ignore[union-attr]
    assert np.all(np.diff(starts) >= T_corr - 1e-9) and starts[-1] < 12.0


def test_a_slower_correction_is_the_same_path_re_timed():
    """T_correct only re-times a correction (the chained system is driftless): at 2 s its
    moves (Δz1, Δz2) are the 0.5 s plan's, each segment 4× longer, its inputs 4× slower
    at the matching instant, and it lands on the same state. Why a slower correction lands
    better on mujoco (docs/arm_hold.md) is the dynamics' tracking, not a different plan."""
    star = chained_from_joint((*TARGET, 0.0), RATIOS)
    z0 = [1.3, star[1] - 1e-3, star[2] + 2e-3, star[3] - 5e-4]
    fast, slow = correction(z0, star, 0.5, 0.3), correction(z0, star, 2.0, 0.3)
    assert [s[1:] for s in slow.segments] == [s[1:] for s in fast.segments]
    assert [s[0] for s in slow.segments] == pytest.approx([4 * s[0] for s in fast.segments])
    for t in np.linspace(0.0, fast.T, 17):
        (u_f, _), (u_s, _) = fast.inputs(float(t)), slow.inputs(4.0 * float(t))
        assert u_s == pytest.approx((u_f[0] / 4, u_f[1] / 4), rel=1e-12, abs=1e-15)
    assert slow.end(z0) == fast.end(z0)
