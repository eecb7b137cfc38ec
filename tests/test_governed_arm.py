"""The governor on the 7.1 arm (its platform on the circle keeps the run's time): the gear
contacts stay inside the governor's friction margin where the ungoverned laws slide
(docs/literature.md, "On mujoco")."""

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.metrics import summarize
from nhmm.run import simulate
from nhmm.scenario import load_scenario

HYBRID = SCENARIOS / "hybrid_7_1_arm.toml"
SINUSOIDAL = SCENARIOS / "lit_7_1_arm_sinusoidal.toml"
PAIR_72_2 = {  # studies/arm_targets_7_1.toml with seed 72, sample 2 (docs/literature.md)
    "arm.start_deg": [-5.114336460565049, -6.848858877051619, -14.001545620239444],
    "arm.target_deg": [-13.538295559895136, -18.39916365892156, 11.727918319124665],
}
FRICTION_MARGIN = 0.8  # the governor's default friction_margin (GovernorConfig)
TORQUE_LIMIT = 0.95 * 5.0  # torque_margin × joint 1's range [N m]


def gear_use(res) -> float:
    """The largest gear friction-cone use |f_t| / (μ f_n) over the run's steps."""
    return summarize(res)["slip"]["gear_friction_use_max"]


def test_the_hybrid_s_astolfi_start_stays_in_the_gear_cone():
    """Seed 72's pair 2: Astolfi, started at its reference velocity, decelerates so hard that
    its gear contacts slide within 10 ms (use 1.0, 4.73 N m on joint 1 ungoverned). The
    bundled hybrid is governed with λ(0) <= lambda_start = 0.6; every step's forces are then
    solved exactly by the governor and kept at most at the friction margin: the measured
    use is the same solve, so it is bounded by the margin itself (0.62 measured), not by a
    tolerance."""
    sc = load_scenario(HYBRID).with_overrides(PAIR_72_2)
    free = simulate(
        sc.with_overrides({"governor.enabled": False}),
        plant="mujoco",
        duration=0.2,
        progress=False,
    )
    assert gear_use(free) >= 0.99  # it slides without the governor
    gov = simulate(sc, plant="mujoco", duration=0.3, progress=False)
    assert gov.governor is not None and gov.governor[0, 0] <= 0.6
    assert gear_use(gov) <= FRICTION_MARGIN
    assert summarize(gov)["torque"]["max_abs"]["ncs_arm/joint1"] <= TORQUE_LIMIT
    assert np.all(np.isfinite(gov.q))


@pytest.mark.slow
def test_the_governed_hybrid_reaches_from_a_start_where_its_gears_slid():
    """The same pair, governed, reaches 1e-3 rad (#23's hold then follows from its
    corrections; 19.8 s measured, 19.7 s ungoverned: the governor costs 0.06 s here) with
    the gear contacts within the margin throughout."""
    sc = load_scenario(HYBRID).with_overrides(PAIR_72_2)
    res = simulate(sc, plant="mujoco", duration=22.0, progress=False)
    s = summarize(res)
    assert s["errors"]["arm_max_joint_rad"] <= 1e-3
    assert s["slip"]["gear_friction_use_max"] <= FRICTION_MARGIN


@pytest.mark.slow
def test_the_governed_sinusoidal_plan_keeps_its_gears_in_the_cone():
    """Open-loop sinusoidal steering: its u2 jumps by b_k at every stage edge (4.5 rad/s in
    η1 at the third stage); ungoverned the gears slide there (use 1.0). Governed, λ is
    braked toward λ_min before each jump the law announces (``time_to_jump``) and the
    contacts stay within the margin; the plan (T = 12 s on the clock) ends within the
    scenario's 20 s."""
    res = simulate(load_scenario(SINUSOIDAL), plant="mujoco", progress=False)
    s = summarize(res)
    assert s["slip"]["gear_friction_use_max"] <= FRICTION_MARGIN
    assert res.governor is not None and res.governor[-1, 1] >= 12.0
