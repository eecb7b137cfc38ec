"""The governor's cruise on the native path (:mod:`nhmm.plants.mujoco.native.cruise`): the
same bits as the per-step governed path, hand-backs to the Python governor included (with
the compiled rate choice off, ``NativeGroup.rate_choice``; ``tests/test_native_govern.py``
compares it with the Python governor)."""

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
    monkeypatch.setattr(NativeGroup, "rate_choice", False)  # hand-backs to Python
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
    monkeypatch.setattr(NativeGroup, "rate_choice", False)  # hand-backs to Python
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


CLOCKED = {
    # the arm alone on the clock (its correcting plans depend on s), the platform's circle
    # tracking on the run's time t
    "hybrid_7_1_arm": 0.6,
    # a time-varying law on the clock (∂_sζr taken apart)
    "lit_7_2_platform_samson": 0.6,
    # a law in q whose jumps the table predicts (the band edge); with the paper's gains
    # λ(0) = 0.024 and λ reaches 1 at 1.925 s (every step before in the Python governor)
    "paper_7_2_platform_zhang_hirschorn": 2.2,
}


def _governed(name):
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml")
    return sc, build_controller(sc, "mujoco"), make_plant("mujoco", sc)


@pytest.mark.parametrize("name", CLOCKED)
def test_the_native_command_is_the_governors_own(name):
    """:func:`.cruise.governed_reference` is :meth:`.GovernedController.reference` (and,
    without λ̇, its ``line``) operation for operation, at random clocks (λ < 1, λ̇ of
    either sign, s ahead of or behind t), states and motions: the same bits. Both call the
    same compiled laws; the parts run at their own clocks, ∂_sζr taken apart."""
    from nhmm.control.base import RobotController
    from nhmm.plants.mujoco.governor import cruising
    from nhmm.plants.mujoco.native import cruise

    _, gov, plant = _governed(name)
    g = np.zeros(cruise.GOV_LEN + 2 * plant.model.nu)
    assert cruising.cruise_laws(plant, gov, g) is not None
    (kp, pp), (ka, pa) = RobotController(gov.platform, gov.arm).compiled_laws()
    kinds = np.array([kp, ka], dtype=np.int64)
    rng = np.random.default_rng(7)
    q0 = np.asarray(plant.q_feedback, dtype=float)
    for _ in range(50):
        t = float(rng.uniform(0.0, 3.0))
        c = gov.clock
        c.t0, c.s0 = t - rng.uniform(0.0, 0.01), float(rng.uniform(0.0, 3.0))
        c.lam0, c.lam_dot = float(rng.uniform(0.2, 1.0)), float(rng.normal(0.0, 5.0))
        gov.forget()
        cruising.clock_in(gov, g)
        q = q0 + rng.normal(0.0, 0.02, 8)
        z = rng.normal(0.0, 0.3, 4)
        for rate in (True, False):
            zr, zrd = np.empty(4), np.empty(4)
            assert (
                cruise.governed_reference(
                    g, kinds, pp, pa, t, q, z, rate, zr, zrd, np.empty(4), np.empty(4)
                )
                == 0
            )
            if rate:
                want = gov.reference(t, q, z)
            else:
                want = gov.line(t, q, z)[1:]
            np.testing.assert_array_equal(zr, want[0])
            np.testing.assert_array_equal(zrd, want[1])


@pytest.mark.parametrize("name", CLOCKED)
def test_a_clocked_governed_run_cruises_natively(name, monkeypatch):
    """The laws on their own clocks: the native loop cruises most steps and hands the rest
    to the Python governor, with the bits of the per-step path (which cruises in the same
    compiled calls and governs in the same Python)."""
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.steps import NativeSteps

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    sc, ctrl, plant = _governed(name)
    assert plant.why_not_native(ctrl) is None
    monkeypatch.setattr(NativeGroup, "rate_choice", False)  # hand-backs to Python
    handed = []
    govern = NativeGroup.govern
    monkeypatch.setattr(NativeGroup, "govern", lambda self, j: handed.append(1) or govern(self, j))
    searched = []
    torque = governing.Governing.torque
    monkeypatch.setattr(
        governing.Governing, "torque", lambda self, *a: searched.append(1) or torque(self, *a)
    )
    native = _run(sc, CLOCKED[name])
    n_handed = len(handed)
    assert len(searched) == n_handed < native.steps  # cruised through the others
    searched.clear()
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    per_step = _run(sc, CLOCKED[name])
    assert len(searched) == n_handed
    assert native.outcome == per_step.outcome and native.steps == per_step.steps
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque", "governor"):
        np.testing.assert_array_equal(getattr(native, field), getattr(per_step, field), field)
    assert native.extra["governor"] == per_step.extra["governor"]
