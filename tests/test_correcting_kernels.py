"""The correcting laws in the compiled table (nhmm.control.ncs_correcting, astolfi_correcting):
the same run on the compiled and the reference path across their re-plans, and the native
loop bit-identical to the per-step kernels when it hands a plan to Python."""

from __future__ import annotations

import numpy as np
import pytest

from nhmm.bundled import bundled_scenario_dir
from nhmm.controllers import build_controller
from nhmm.run import simulate
from nhmm.scenario import load_scenario

SHORT = {  # each crosses its law's events in a short run (scenario keys, validated)
    "feedback_7_1_arm": {"arm.controller.T": 1.0, "arm.controller.T_correct": 0.5},
    "hybrid_7_1_arm": {"arm.controller.x1_switch": 1.9, "arm.controller.T_correct": 0.5},
}
KINEMATIC = {  # the kinematic plan lands within the bundled band (5e-12 rad off): a band
    # of 1e-14 corrects that once (to 2e-16) and then holds, both far from its edges
    "feedback_7_1_arm": {"arm.controller.tolerance": 1e-14},
    "hybrid_7_1_arm": {},
}
EVENT = {"feedback_7_1_arm": "plan_end_s", "hybrid_7_1_arm": "switch_s"}


def _scenario(name: str, extra: dict | None = None):
    return load_scenario(bundled_scenario_dir() / f"{name}.toml").with_overrides(
        {**SHORT[name], **(extra or {})}
    )


@pytest.mark.parametrize("name", SHORT)
def test_the_compiled_law_is_the_reference_across_its_re_plans(name, monkeypatch):
    """On the kinematic plant (RK4 of q̇ = G ζr) for 3 s: a correction, planned in Python
    from the measured q of each path. The paths' ζr differ by rounding (≈1e-16 of their
    scale); a correction planned from an error e changes by ≈ 1e-16/e of itself (Δ =
    e4/(z3 + e3/2), w = e3/Δ), and its inputs are ≲ sqrt(z3* e) (module doc of
    ncs_correcting): at e = 5e-12 that is 2e-5 × 2e-6, 1e-9 of the scale bounds it."""
    sc = _scenario(name, KINEMATIC[name])
    runs = {}
    for flag in ("1", "0"):
        monkeypatch.setenv("NHMM_COMPILED", flag)
        runs[flag] = simulate(sc, plant="kinematic", duration=3.0, progress=False)
    fast, ref = runs["1"], runs["0"]
    ev_f, ev_r = fast.extra["events"]["arm"], ref.extra["events"]["arm"]
    assert ev_f == ev_r and ev_f["correction_start_s"] and ev_f[EVENT[name]]
    for field in ("q", "zeta_ref", "zeta_ref_dot"):
        a, b = getattr(fast, field), getattr(ref, field)
        scale = max(float(np.abs(b).max()), 1e-300)
        assert float(np.abs(a - b).max()) <= 1e-9 * scale, field


def test_the_native_loop_hands_the_hybrid_s_plans_to_python_bit_identically(monkeypatch):
    """The ungoverned hybrid on mujoco for 0.6 s switches at once (x1_switch 1.9: at
    ln(2/1.9) = 0.05 s), brakes 0.25 s and starts its first correction (a PLAN that the
    native loop hands to Python): native and per-step make the same calls, the same bits."""
    from nhmm.plants import make_plant
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.steps import NativeSteps

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    sc = _scenario("hybrid_7_1_arm", {"governor.enabled": False})
    plant = make_plant("mujoco", sc)
    assert plant.why_not_native(build_controller(sc, "mujoco")) is None
    native = simulate(sc, plant="mujoco", duration=0.6, progress=False)
    assert native.extra["events"]["arm"]["correction_start_s"]
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    per_step = simulate(sc, plant="mujoco", duration=0.6, progress=False)
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque"):
        np.testing.assert_array_equal(getattr(native, field), getattr(per_step, field), field)
    assert native.extra["events"] == per_step.extra["events"]
