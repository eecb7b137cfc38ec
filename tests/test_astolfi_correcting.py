"""The Astolfi hybrid (nhmm.control.astolfi_correcting): Astolfi's exponential approach until
|x1| <= x1_switch, a brake that re-times the law (ζr continuous), then correcting plans
that land on the target; on mujoco a short run reaches the target."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.control.astolfi import AstolfiLaw
from nhmm.control.astolfi_correcting import CHECK_EVERY_S, AstolfiCorrecting
from nhmm.control.ncs_correcting import Corrector
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.metrics import summarize
from nhmm.run import simulate
from nhmm.scenario import load_scenario

TARGET = np.radians([10.0, 10.0, 10.0])
SC = SCENARIOS / "hybrid_7_1_arm.toml"


def _err(res) -> np.ndarray:
    return np.max(np.abs(res.q[:, 3:6] - TARGET), axis=1)


@pytest.fixture(scope="module")
def kinematic_run():
    sc = load_scenario(SC)
    return sc, simulate(sc, plant="kinematic", duration=12.0, progress=False)


def test_switch_comes_when_astolfi_puts_x1_at_the_switching_value(kinematic_run):
    """On the kinematic arm u1 = −k x1 gives x1(t) = x1(0) e^{−kt} exactly, so the switch
    comes at t_S = ln(|x1(0)|/x1_switch)/k, seen within one check period (5 ms) + one step;
    φ follows e^{−kt} until then."""
    sc, res = kinematic_run
    c = sc.arm.controller
    x1_0 = sc.arm.phi_start - sc.arm.phi_target
    t_s = math.log(abs(x1_0) / c.x1_switch) / c.k
    i = np.searchsorted(res.t, t_s - 0.05)
    assert res.q[i, 6] - sc.arm.phi_target == pytest.approx(
        x1_0 * math.exp(-c.k * res.t[i]), rel=1e-6
    )
    corrector = Corrector(GearRatios(1.0, 1.0), tuple(TARGET))
    law = AstolfiCorrecting(
        sc.arm.phi_target, AstolfiLaw.from_poles(4, c.k), corrector, c.x1_switch
    )
    q = res.q[:, 3:7]
    switched = next(t for t, qq in zip(res.t, q, strict=True) if law.at_step(t, qq))
    assert t_s <= switched <= t_s + CHECK_EVERY_S + sc.integration.dt
    assert law.switched_at == switched


def test_the_brake_keeps_zeta_ref_continuous(kinematic_run):
    """A continuous ζr changes between samples by at most max|ζ̇r|·dt (mean value theorem;
    ×2 for the sampled ζ̇r). Without the brake the switch jumps by |ζr_A| ≈ k·x1_switch."""
    sc, res = kinematic_run
    dt = sc.integration.log_dt
    jump = np.max(np.abs(np.diff(res.zeta_ref[:, 2:], axis=0)), axis=0)
    bound = 2.0 * np.max(np.abs(res.zeta_ref_dot[:, 2:]), axis=0) * dt
    assert np.all(jump <= bound)


def test_the_first_correction_lands_on_the_target(kinematic_run):
    """From 0.47 rad off after the brake, the first correction is exact for the chained
    system: at its end (the next tick of the 2 s correction clock) the kinematic arm is at
    θ* to RK4 accuracy at dt = 1 ms (measured 1.6e-7; bound 1e-6), and stays there."""
    _, res = kinematic_run
    err = _err(res)
    assert err[np.searchsorted(res.t, 3.0)] > 0.1  # far off mid-way through the first correction
    assert np.max(err[res.t >= 10.0 - 1e-9]) < 1e-6


def test_x1_switch_inside_the_band_is_refused():
    law = AstolfiLaw.from_poles(4, 1.0)
    with pytest.raises(ControllerSetupError, match="x1_switch"):
        AstolfiCorrecting(2.0, law, Corrector(GearRatios(1.0, 1.0), tuple(TARGET)), 1e-9)


def test_on_mujoco_the_hybrid_reaches_the_target():
    """hybrid_7_1_arm on mujoco (Astolfi alone diverges at |x1| ≈ 0.57): at the 8 s tick
    (the end of its second 2 s correction, from 3.4e-4 rad) the arm is inside the 1e-5 band
    (measured 6.6e-7; the bound is the worst landing ratio measured at T_correct = 2 s, 8e-3,
    docs/arm_hold.md, × 3.4e-4 = 2.7e-6, with margin), friction-cone use below 0.9, and no
    motor torque at its limit. The scenario governs the arm (λ(0) <= 0.6), so the tick is
    where the law's clock reaches 8 s (0.04 s later in run time; measured)."""
    sc = load_scenario(SC)
    res = simulate(sc, plant="mujoco", duration=8.2, progress=False)
    assert res.completed and res.governor is not None
    tick = int(np.argmax(res.governor[:, 1] >= 8.0 - 1e-9))
    assert res.governor[tick, 1] >= 8.0 - 1e-9
    assert _err(res)[tick] < sc.arm.controller.tolerance < _err(res)[0]  # type: ignore[union-attr]
    s = summarize(res)
    assert s["slip"]["gear_friction_use_max"] < 0.9 and s["slip"]["wheel_friction_use_max"] < 0.9
    from nhmm.plants import make_plant

    m = make_plant("mujoco", sc).model
    for i, name in enumerate(res.torque_names):
        limit = float(m.actuator(name).ctrlrange[1])
        assert np.max(np.abs(res.torque[:, i])) < limit, name
