"""The kinematic plant's native path (:mod:`nhmm.plants.kinematic_native`) against its
Python loop (:meth:`nhmm.plants.base.Plant.run_steps` over
:meth:`~nhmm.plants.kinematic.KinematicPlant.step`).

Both evaluate the same compiled laws (:mod:`nhmm.control.kernels`) and the same
``robot_qdot`` in the same order, so their logged rows are the same bits. The one
exception is the NCS polynomial plan: the Python step evaluates its Python
:meth:`~nhmm.control.ncs_polynomial.NCSPolynomial.zeta_ref`, the native one its kernel
twin (``ncs_arm``), which agree to rounding (``tests/test_compiled.py``); see
:data:`ROUNDING`.
"""

from __future__ import annotations

import numpy as np
import pytest

from nhmm.bundled import bundled_scenario_dir, bundled_scenarios
from nhmm.control.ncs_polynomial import NCSPolynomial
from nhmm.controllers import build_controller
from nhmm.plants import kinematic_native, make_plant
from nhmm.plants.base import Plant
from nhmm.plants.kinematic import KinematicPlant
from nhmm.run import simulate
from nhmm.run_log import RunLogger
from nhmm.run_plan import initial_q
from nhmm.scenario import load_scenario

DURATION = 2.0
"""Simulated time [s] of each bundled scenario's comparison (2000 steps at 1 ms; 2e5 for
Zhang–Hirschorn at 1e-5 s)."""
ROUNDING = 1e-12
"""The NCS plan's Python and kernel forms differ by a few ulp per stage evaluation; over
2000 RK4 steps (8000 evaluations, an open-loop plan whose error adds, not grows) that is
below 8000 × 4 ulp ≈ 7e-12 of q's scale in the worst case; 1e-12 as the compiled path's
own tolerance (``tests/test_compiled.py`` TOL); 1.1e-16 measured."""
FIELDS = ("t", "q", "zeta", "zeta_ref", "zeta_ref_dot")


@pytest.fixture
def stretches(monkeypatch):
    """The native stretches' statuses, as run (a list that fills)."""
    seen: list[int] = []
    run = kinematic_native.run_stretch

    def counted(*args):
        out = run(*args)
        seen.append(int(out[0]))
        return out

    monkeypatch.setattr(kinematic_native, "run_stretch", counted)
    return seen


def _python_loop(monkeypatch):
    monkeypatch.setattr(KinematicPlant, "run_steps", Plant.run_steps)


def _both(sc, monkeypatch, duration):
    native = simulate(sc, plant="kinematic", duration=duration, progress=False)
    with monkeypatch.context() as m:
        _python_loop(m)
        python = simulate(sc, plant="kinematic", duration=duration, progress=False)
    return native, python


def _same(native, python, name, ncs_plan=False):
    assert native.outcome == python.outcome, name
    for field in FIELDS:
        a, b = getattr(native, field), getattr(python, field)
        if ncs_plan and field == "q":
            assert a.shape == b.shape, name
            err = float(np.abs(a - b).max()) / max(float(np.abs(b).max()), 1e-300)
            assert err <= ROUNDING, f"{name} q: {err:.3g} of its scale"
        else:
            np.testing.assert_array_equal(a, b, f"{name} {field}")


@pytest.mark.parametrize("path", bundled_scenarios(), ids=lambda p: p.stem)
def test_every_bundled_scenario_runs_natively_as_the_python_loop(path, monkeypatch, stretches):
    sc = load_scenario(path)
    controller = build_controller(sc, "kinematic")
    assert make_plant("kinematic", sc).why_not_native(controller) is None
    native, python = _both(sc, monkeypatch, DURATION)
    assert native.completed and stretches  # it ran, and natively
    ncs = any(isinstance(p, NCSPolynomial) for p in (controller.platform, controller.arm))
    _same(native, python, path.stem, ncs_plan=ncs)


def test_a_plan_made_in_python_hands_its_step_back_and_the_run_goes_on(monkeypatch, stretches):
    """The correcting law's plan of 0.1 s, then its correction, planned in Python at 0.1 s
    (status STEP), and the stretch goes on natively: the same bits as the Python loop."""
    sc = load_scenario(bundled_scenario_dir() / "feedback_7_1_arm.toml").with_overrides(
        {
            "arm.controller.T": 0.1,
            "arm.controller.T_correct": 0.05,
            "arm.phi_target": 0.1,
            "arm.target_deg": [-9.0, -9.0, -9.0],
        }
    )
    native, python = _both(sc, monkeypatch, 0.5)
    assert stretches.count(kinematic_native.STEP) >= 1
    assert native.extra["events"] == python.extra["events"]
    assert native.extra["events"]["arm"]["correction_start_s"] == [0.1]
    _same(native, python, "feedback_7_1_arm")


def _failing(name, dt, every, native, n=100):
    """Run ``n`` steps of ``dt`` [s] (beyond the law's stable step: the run fails), the
    plant driven directly; (error, log.k, log.rows, logged q, final q)."""
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml")
    controller = build_controller(sc, "kinematic")
    plant = make_plant("kinematic", sc)
    plant.reset(initial_q(sc))
    log = RunLogger(plant, controller, n + 1, every, sc.arm is not None, None, False)
    run = plant.run_steps if native else (lambda *a: Plant.run_steps(plant, *a))
    with pytest.raises(Exception) as err:
        run(controller, dt, n, log)
    return (type(err.value), str(err.value)), log.k, log.rows, log.q[: log.rows], plant.q


@pytest.mark.parametrize(
    ("name", "dt", "every"),
    [
        ("lit_7_1_arm_homogeneous", 0.15, 1),  # off the arm's chart at step 46, in a stage
        ("lit_7_1_arm_homogeneous", 0.15, 3),  # the same between logged rows
        ("lit_7_1_arm_homogeneous", 0.175, 3),
        ("lit_7_2_platform_homogeneous", 0.5, 1),  # non-finite at a logged row
        ("lit_7_2_platform_homogeneous", 0.5, 3),
        ("lit_7_2_platform_samson", 5.0, 1),  # an infinite angle: math.cos raises
    ],
)
def test_a_failing_run_fails_as_the_python_loop_at_the_same_step(name, dt, every, stretches):
    native = _failing(name, dt, every, True)
    python = _failing(name, dt, every, False)
    assert native[0] == python[0]
    assert native[1:3] == python[1:3] and native[1] > 1  # log.k and rows, mid-run
    np.testing.assert_array_equal(native[3], python[3])
    np.testing.assert_array_equal(native[4], python[4])
    assert stretches and stretches[-1] != kinematic_native.OK


def test_with_the_compiled_path_off_the_python_loop_runs(monkeypatch, stretches):
    monkeypatch.setenv("NHMM_COMPILED", "0")
    sc = load_scenario(bundled_scenario_dir() / "lit_7_2_platform_samson.toml")
    controller = build_controller(sc, "kinematic")
    assert "NHMM_COMPILED=0" in (make_plant("kinematic", sc).why_not_native(controller) or "")
    assert simulate(sc, plant="kinematic", duration=0.05, progress=False).completed
    assert not stretches


def test_a_recorded_run_records_what_the_python_loop_records(tmp_path, monkeypatch, stretches):
    """A run whose recorders draw from its rows logs each row in Python (status ROW): the
    MCAP holds the same messages, to the bit, as the Python loop's."""
    from test_recording import read_mcap

    sc = load_scenario(bundled_scenario_dir() / "lit_7_2_platform_samson.toml")
    native = simulate(
        sc, plant="kinematic", duration=0.6, progress=False, record_dir=tmp_path / "n"
    )
    assert kinematic_native.ROW in stretches
    with monkeypatch.context() as m:
        _python_loop(m)
        loop = simulate(
            sc, plant="kinematic", duration=0.6, progress=False, record_dir=tmp_path / "p"
        )
    _same(native, loop, "lit_7_2_platform_samson recorded")
    a, b = read_mcap(tmp_path / "n" / "run.mcap")[1], read_mcap(tmp_path / "p" / "run.mcap")[1]
    assert a.keys() == b.keys() and a["/tf"]
    for topic in a:
        assert a[topic] == b[topic], topic
