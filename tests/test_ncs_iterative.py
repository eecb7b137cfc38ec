"""Iterative NCS steering: re-planning from the measured state, on the smallest swing."""

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.control.ncs_iterative import IterativeNCS
from nhmm.controllers import build_controller
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.run import simulate
from nhmm.scenario import load_scenario

TARGET = tuple(np.radians([10.0, 10.0, 10.0]))
Q0 = (*np.radians([-10.0, -10.0, -10.0]), 0.0)


def make(**kw):
    return IterativeNCS(GearRatios(1.0, 1.0), TARGET, Q0, 2.0, 10.0, **kw)


def test_exact_plant_needs_one_plan_then_holds():
    """On the kinematic plant the first plan is exact (error ~1e-15 <= tolerance): no second
    plan, and ζr = 0 from T on."""
    sc = load_scenario(SCENARIOS / "iterative_7_1_arm_ncs.toml")
    res = simulate(sc, duration=15.0, progress=False)
    ctl = build_controller(sc)
    assert res.completed
    err = np.abs(res.q[:, 3:6] - np.asarray(TARGET))
    assert np.max(err[res.t >= 10.0]) < 1e-9
    assert np.all(res.zeta_ref[res.t > 10.0, 2:] == 0.0)
    assert isinstance(ctl.arm, IterativeNCS)


def test_replans_from_a_perturbed_state_with_a_smaller_swing_that_reaches_the_target():
    """At the end of a plan, a measured error well above the tolerance starts a new plan from
    that very state; the plan ends exactly on θ* (NCS is exact on the chained form) and swings
    less than the first plan did."""
    ctl = make()
    q = np.array([*TARGET, 2.0]) + np.array([0.0, 1e-3, -2e-3, 0.0])
    assert not ctl.at_step(9.0, q)  # before the first plan's end: nothing happens
    assert ctl.at_step(10.0, q)
    t0, eps, delta, exc = ctl.history[-1]
    assert (t0, eps) == (10.0, pytest.approx(2e-3))
    assert np.allclose(ctl.current.nominal_q(0.0), q, atol=1e-12)
    assert np.allclose(ctl.current.nominal_q(10.0)[:3], TARGET, atol=1e-12)
    assert ctl.current.nominal_q(10.0)[3] == pytest.approx(2.0 + delta)
    first = make()
    assert exc < first.excursion


def test_holds_within_tolerance_or_after_the_last_plan():
    near = np.array([*TARGET, 2.0]) + np.array([0.0, 1e-7, 0.0, 0.0])
    ctl = make(tolerance=1e-6)
    assert not ctl.at_step(10.0, near)
    assert ctl.reference(10.5, near, (0.0, 0.0)) == ((0.0, 0.0), (0.0, 0.0))
    far = np.array([*TARGET, 2.0]) + np.array([0.0, 1e-3, 0.0, 0.0])
    single = make(plans=1)
    assert not single.at_step(10.0, far)  # plans = 1: never re-plans


def test_bad_settings_refused():
    with pytest.raises(ControllerSetupError, match="plans"):
        make(plans=0)
    with pytest.raises(ControllerSetupError, match="tolerance"):
        make(tolerance=-1.0)


def test_replanning_forgets_the_reference_memo():
    """The run loop's log and control share a memo keyed on (t, q, ζ); a re-plan must drop
    it, and the references after it come from the new plan (the old one has ended: ζr = 0)."""
    sc = load_scenario(SCENARIOS / "iterative_7_1_arm_ncs.toml")
    ctl = build_controller(sc)
    q = np.zeros(8)
    q[3:7] = [*TARGET, 2.0]
    q[4] += 1e-3
    assert np.all(ctl.reference(10.0, q, np.zeros(4))[0][2:] == 0.0)  # memo now holds it
    assert ctl.memoized
    ctl.at_step(10.0, q)
    assert not ctl.memoized
    assert np.any(ctl.reference(15.0, q, np.zeros(4))[0][2:] != 0.0)  # mid-way in plan 2
