"""The correcting arm laws hold (nhmm.control.ncs_correcting's dead-band and conditional
integral): the policy itself, each law's hold on the kinematic plant (exact), and a short
hold on mujoco measured over a window, not at an instant."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.control.ncs_correcting import (
    ACTIVE,
    BAND,
    CORR,
    DUR,
    IMPROVE,
    RESUME,
    CorrectingNCS,
    Corrector,
)
from nhmm.kinematics.ncs_arm import GearRatios, chained_from_joint
from nhmm.metrics import summarize, window_stats
from nhmm.outputs import run_errors
from nhmm.run import simulate
from nhmm.scenario import load_scenario

RATIOS = GearRatios(1.0, 1.0)
TARGET = tuple(np.radians([10.0, 10.0, 10.0]).tolist())
TOL = 1e-5


def q_off(d: tuple[float, float, float]) -> np.ndarray:
    """(θ1, θ2, θ3, φ) at θ* + d [rad]."""
    return np.array([*(np.array(TARGET) + np.array(d)), 2.0])


class Policy:
    """The corrector's policy as the law runs it: a CorrectingNCS whose first plan ends at
    1 ms, so every check below (t ≥ 10 s) is the corrector's (its state is in the law's p).
    """

    def __init__(self, **kw: float) -> None:
        self.corrector = Corrector(RATIOS, TARGET, **kw)
        self.law = CorrectingNCS(tuple(q_off((0.0, 0.0, 0.0))), 2.5, 1e-3, self.corrector)
        self.c = int(self.law.p[2]) + CORR

    def at_step(self, t: float, q: np.ndarray) -> bool:
        return self.law.at_step(t, q)

    def zeta_ref(self, t: float, q: np.ndarray) -> tuple[float, float]:
        return self.law.zeta_ref(t, q)

    @property
    def corrections(self) -> int:
        return self.corrector.corrections

    @property
    def band(self) -> float:
        """The floor's band (0 until the corrector holds at a floor)."""
        return float(self.law.p[self.c + BAND])

    @property
    def active(self) -> bool:
        return bool(self.law.p[self.c + ACTIVE])

    @property
    def T(self) -> float:
        """The active correction's duration [s]."""
        return float(self.law.p[self.c + DUR])


def test_dead_band_with_hysteresis():
    """In the band no correction starts; a held arm is corrected again only beyond
    RESUME × tolerance, and a correcting one stops as soon as it is back in the band."""
    c = Policy(tolerance=TOL)
    assert c.at_step(10.0, q_off((0.5 * TOL, 0.0, 0.0)))  # first call: ζr's law changes
    assert c.corrections == 0
    assert not c.at_step(10.5, q_off((0.0, 1.5 * TOL, 0.0)))  # held: 1.5 tol < RESUME tol
    assert c.corrections == 0
    assert c.at_step(11.0, q_off((0.0, 0.0, 5 * TOL)))  # beyond RESUME tol: correct
    assert c.corrections == 1
    end = 11.0 + c.T
    assert c.at_step(end, q_off((0.0, 2 * TOL, 0.0)))  # improved, still outside: again
    assert c.corrections == 2
    end += c.T
    assert c.at_step(end, q_off((0.0, 0.9 * TOL, 0.0)))  # in the band: hold (ζr = 0)
    assert c.corrections == 2 and c.zeta_ref(end + 0.1, q_off((0, 0, 0))) == (0.0, 0.0)


def test_hold_at_the_corrections_floor():
    """A correction that does not take the error below IMPROVE × its start is at the floor:
    the arm is held there, and corrected again only beyond RESUME × that error."""
    c = Policy(tolerance=TOL)
    c.at_step(10.0, q_off((0.0, 1e-3, 0.0)))
    assert c.corrections == 1
    end = 10.0 + c.T
    e1 = 0.8 * 1e-3  # > IMPROVE × 1e-3: no better
    assert IMPROVE * 1e-3 < e1
    assert c.at_step(end, q_off((0.0, e1, 0.0)))  # held at e1
    assert c.corrections == 1
    assert not c.at_step(end + 1.0, q_off((0.0, 0.99 * RESUME * e1, 0.0)))
    assert c.at_step(end + 2.0, q_off((0.0, 1.01 * RESUME * e1, 0.0)))
    assert c.corrections == 2


def test_integral_only_on_a_persistent_error():
    """The aim's bias grows only when two successive corrections end off the same way (a
    bias such as creep); a landing error that flips sign (a swing) leaves it alone."""
    star = chained_from_joint((*TARGET, 0.0), RATIOS)
    c = Policy(ki=0.5, tolerance=0.0)
    t = 10.0
    for d3 in (1e-4, -4e-5, 1.5e-5):  # alternating, each < IMPROVE × the last: no bias
        c.at_step(t, q_off((0.0, d3, 0.0)))
        t += c.T
    assert c.corrections == 3 and c.corrector._bias == [0.0, 0.0, 0.0, 0.0]
    z = chained_from_joint(q_off((0.0, 6e-6, 0.0)), RATIOS)
    c.at_step(t, q_off((0.0, 6e-6, 0.0)))  # the same sign as the last: integrate
    assert c.corrector._bias[2] == pytest.approx(0.5 * (star[2] - z[2]), rel=1e-12)


@pytest.mark.parametrize("name", ["feedback_7_1_arm", "hybrid_7_1_arm"])
def test_hold_on_the_kinematic_plant_is_exact(name):
    """On the kinematic arm the first law lands within the band (the NCS plan exactly, the
    hybrid's first correction to RK4's 1.6e-7 rad), so no correction follows: ζr = 0 and the
    arm stands still, its error one constant over 20–30 s (max = median, RMS equal to
    rounding), far below the band."""
    sc = load_scenario(SCENARIOS / f"{name}.toml")
    res = simulate(sc, plant="kinematic", duration=30.0, progress=False)
    w = window_stats(res.t, run_errors(res)["arm_max_joint_rad"], 20.0)
    assert w["max"] == w["median"] and w["rms"] == pytest.approx(w["max"], rel=1e-12)
    assert w["max"] < 1e-6 < sc.arm.controller.tolerance  # type: ignore[union-attr]
    assert np.all(res.zeta_ref[res.t >= 20.0][:, 2:] == 0.0)  # the arm's ζr: held still


@pytest.mark.parametrize("name", ["feedback_7_1_arm", "hybrid_7_1_arm"])
def test_short_hold_on_mujoco(name):
    """18 s on mujoco, the full robot on its circle: over 15–18 s (after the corrections) the
    largest joint error is ≤ 2.5e-5 rad (the issue's goal; measured over 20–60 s: 1.7e-6
    for feedback_7_1_arm, docs/arm_hold.md) and it moves by at most the creep bound over
    those 3 s plus 1e-7 (tests/test_creep.py: 1e-7 rad/s): the arm is held, not swung by
    corrections (a correction from 1e-5 swings it ~1e-3)."""
    sc = load_scenario(SCENARIOS / f"{name}.toml")
    res = simulate(sc, plant="mujoco", duration=18.0, progress=False)
    e = run_errors(res)["arm_max_joint_rad"]
    w = window_stats(res.t, e, 15.0)
    assert w["max"] <= 2.5e-5, w
    inside = e[res.t >= 15.0]
    assert float(np.ptp(inside)) <= 1e-7 * 3.0 + 1e-7, np.ptp(inside)
    s = summarize(res)
    assert s["slip"]["gear_friction_use_max"] <= 0.9 and s["slip"]["wheel_friction_use_max"] <= 0.9
    assert math.isfinite(w["rms"])  # type: ignore[arg-type]


def test_a_helping_correction_resets_the_strikes(monkeypatch):
    """With STRIKES = 2 (design F of docs/arm_hold.md) one correction that does not help is
    not the floor: the corrector corrects on; a second one in a row is, and a correction
    that helps in between starts the count again."""
    monkeypatch.setattr("nhmm.control.ncs_correcting.STRIKES", 2)
    monkeypatch.setenv("NHMM_COMPILED", "0")  # a compiled kernel keeps the STRIKES it saw
    c = Policy(tolerance=TOL)
    t = 10.0
    for e, corrections in ((1e-3, 1), (0.8e-3, 2), (0.3e-3, 3), (0.28e-3, 4)):
        c.at_step(t, q_off((0.0, e, 0.0)))  # no strike, strike, help (reset), strike
        assert c.corrections == corrections and c.band == 0.0
        t += c.T
    assert c.at_step(t, q_off((0.0, 0.25e-3, 0.0)))  # the second strike in a row: hold
    assert c.corrections == 4 and c.band == pytest.approx(0.25e-3, rel=1e-12)
    assert not c.active
