"""The governor's cruise on the native path (:mod:`nhmm.plants.mujoco.native.cruise`): the
same bits as the per-step governed path, hand-backs to the Python governor included."""

import numpy as np
import pytest

from nhmm.bundled import bundled_scenario_dir
from nhmm.controllers import build_controller
from nhmm.plants import make_plant
from nhmm.plants.mujoco.governor import governing
from nhmm.plants.mujoco.native.group import NativeGroup
from nhmm.run import simulate
from nhmm.scenario import load_scenario

CASES = {
    # λ = 1 throughout; the first step hands back (no slip measured yet)
    "traction_7_2_platform_astolfi": 1.0,
    # the paper's gains on mujoco: λ drops below 1, the Python governor's stretches
    "paper_7_2_platform_astolfi": 1.0,
}
PLAIN = {"platform.controller.restarts": 0}  # Astolfi's law itself: no jumps predicted
LAWS = {"plain": PLAIN, "restarts": {}}
"""Astolfi's law, and the bundled law with restarts (its jumps predicted in the table)."""
JUMP = {"platform.start": [1.0, 1.0, 0.09], "platform.controller.x1_deadband": 0.095}
"""x1(0) = 0.09 inside a band of 0.095 while ξ is not: a move out at the first check
(CHANGED), its end at x1 = 0.1 (PLAN: the restarted law) at the clock's s ≈ 0.26 s, the
braking ahead of it (σ finite) on the steps between: every step a jump's."""


def _run(sc, duration):
    return simulate(sc, plant="mujoco", duration=duration, progress=False)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name", CASES)
def test_the_native_cruise_is_bit_identical_to_the_per_step_governor(name, law, monkeypatch):
    """Each step the native loop cruises through makes the per-step path's compiled calls,
    and each it hands back runs the same Python governor: the same bits, λ and s too."""
    from nhmm.control.kernel_part import KernelPart
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.steps import NativeSteps

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml").with_overrides(LAWS[law])
    plant = make_plant("mujoco", sc)
    assert plant.why_not_native(build_controller(sc, "mujoco")) is None
    handed = []
    govern = NativeGroup.govern
    monkeypatch.setattr(NativeGroup, "govern", lambda self, j: handed.append(1) or govern(self, j))
    plans = []
    plan_due = KernelPart.plan_due
    monkeypatch.setattr(
        KernelPart, "plan_due", lambda self, t, q: plans.append(t) or plan_due(self, t, q)
    )
    searched = []
    torque = governing.Governing.torque
    monkeypatch.setattr(
        governing.Governing, "torque", lambda self, *a: searched.append(1) or torque(self, *a)
    )
    native = _run(sc, CASES[name])
    native_plans, n_handed = list(plans), len(handed)
    plans.clear()
    assert n_handed >= 1 and len(searched) == n_handed  # the Python governor ran only there
    searched.clear()
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    per_step = _run(sc, CASES[name])
    assert len(searched) == n_handed  # the per-step path left the same steps to Python
    assert plans == native_plans  # the same restarts, at the same clock s
    assert native.steps == per_step.steps > n_handed  # and cruised through the others
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque", "governor"):
        np.testing.assert_array_equal(getattr(native, field), getattr(per_step, field), field)
    assert native.extra["slip"] == per_step.extra["slip"]
    assert native.extra["governor"] == per_step.extra["governor"]


def test_a_restart_is_the_same_on_both_paths(monkeypatch):
    """A restart's move (CHANGED) and its plan (PLAN, made in Python at the hand-back) and
    the braking ahead of them: the native loop hands those steps back, the same bits."""
    from nhmm.control.kernel_part import KernelPart
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.steps import NativeSteps

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    sc = load_scenario(bundled_scenario_dir() / "traction_7_2_platform_astolfi.toml")
    sc = sc.with_overrides(JUMP)
    plans = []
    plan_due = KernelPart.plan_due
    monkeypatch.setattr(
        KernelPart, "plan_due", lambda self, t, q: plans.append(t) or plan_due(self, t, q)
    )
    native = _run(sc, 1.5)
    native_plans = list(plans)
    plans.clear()
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    per_step = _run(sc, 1.5)
    assert len(native_plans) >= 1 and plans == native_plans
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque", "governor"):
        np.testing.assert_array_equal(getattr(native, field), getattr(per_step, field), field)


def test_astolfi_with_restarts_cruises_natively():
    """Astolfi with restarts predicts its jumps in the law table: its governed run is native."""
    sc = load_scenario(bundled_scenario_dir() / "traction_7_2_platform_astolfi.toml")
    plant = make_plant("mujoco", sc)
    assert plant.why_not_native(build_controller(sc, "mujoco")) is None
