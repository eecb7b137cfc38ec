"""The compiled path (numba kernels) against the reference (NumPy) path.

As MuJoCo tests its rollout against a Python loop: every bundled scenario runs on the
mujoco plant both ways, and every logged array (q, ζ, ζr, ζ̇r, torques, λ) and the slip
summary must agree to 1e-12 of the array's own scale. Both paths do the same arithmetic
in another order (loops against BLAS, one dense M Ġζ against MuJoCo's recursion), so
they differ by rounding, ~1e-16 at the first step; the closed loop (Km = 200, stiff
contacts) carries that along, measured ≤ 3e-13 of the torque's scale over 50 control
steps. A governed run (the 7.2 files on mujoco) amplifies it faster: its λ̇ comes from a
root search on MuJoCo's constraint solves, whose iterates magnify a rounding difference
(ζ̇r and τ: 1e-13 of their scale after 10 steps, 1e-12 after 20, 1e-11 after 100,
measured); those runs are compared over 10 steps, at GOVERNED_TOL: the largest measured
after 10 steps is 2.0e-12 of ζ̇r's scale (``lit_7_2_platform_homogeneous``, whose
time-varying law feeds the search a ζ̇r that changes every step), and 1e-11 is 5× that.
The kernels' parts are also compared one by one at a state.
"""

from __future__ import annotations

import numpy as np
import pytest

from nhmm.bundled import bundled_scenario_dir, bundled_scenarios
from nhmm.controllers import build_controller, governor_enabled
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants import make_plant
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.run import simulate
from nhmm.scenario import load_scenario

pytestmark = pytest.mark.usefixtures("compiled_path")  # its subject (conftest)

pytest.importorskip("numba")

STEPS = 50
GOVERNED_STEPS = 10
TOL = 1e-12
GOVERNED_TOL = 1e-11


def _close(a: np.ndarray, b: np.ndarray, what: str, tol: float = TOL) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, what
    scale = max(float(np.abs(b).max(initial=0.0)), 1e-300)
    err = float(np.abs(a - b).max(initial=0.0)) / scale
    assert err <= tol, f"{what}: compiled vs reference differ by {err:.3g} of their scale"


@pytest.mark.parametrize("path", bundled_scenarios(), ids=lambda p: p.stem)
def test_every_bundled_scenario_runs_the_same_compiled(path, monkeypatch):
    sc = load_scenario(path)
    name = path.stem
    dt = sc.integration.control_dt or sc.integration.dt
    governed = governor_enabled(sc, "mujoco")
    steps, tol = (GOVERNED_STEPS, GOVERNED_TOL) if governed else (STEPS, TOL)
    runs = {}
    for flag in ("1", "0"):
        monkeypatch.setenv("NHMM_COMPILED", flag)
        runs[flag] = simulate(sc, plant="mujoco", duration=steps * dt, progress=False)
    fast, ref = runs["1"], runs["0"]
    assert fast.status == ref.status and fast.completed
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque"):
        _close(getattr(fast, field), getattr(ref, field), f"{name} {field}", tol)
    if ref.governor is not None:
        _close(fast.governor, ref.governor, f"{name} governor", tol)
    sf, sr = fast.extra["slip"], ref.extra["slip"]
    assert sf.keys() == sr.keys()
    _close([sf[k] for k in sr], [sr[k] for k in sr], f"{name} slip", tol)


def test_the_compiled_path_is_taken():
    """The plant and the laws load their kernels here (numba is a dependency)."""
    sc = load_scenario(bundled_scenario_dir() / "paper_7_1_arm_ncs.toml")
    plant = make_plant("mujoco", sc)
    assert isinstance(plant, MujocoPlant) and plant.step_kernels is not None
    ctrl = build_controller(sc, "mujoco")
    assert ctrl.compiled_laws() is not None
    assert plant.step_kernels.fused(plant, ctrl)


def test_the_kernels_parts_match_the_reference_at_a_state():
    """G, Ġζ, q, ζ and the starred terms at a moving state with the arm off home."""
    fast = MujocoPlant(GearRatios(1.5, 0.8), Parts.BOTH)
    ref = MujocoPlant(GearRatios(1.5, 0.8), Parts.BOTH, compiled=False)
    assert fast.step_kernels is not None and ref.step_kernels is None
    q = np.array([0.3, -0.2, 0.7, 0.4, -0.3, 0.2, 0.5, 0.1])
    zeta = np.array([0.4, -0.6, 0.3, 0.8])
    for p in (fast, ref):
        p.reset(q, zeta)
        for _ in range(7):
            p.advance(None, True)
        import mujoco

        mujoco.mj_step1(p.model, p.data)
    _close(fast.data.qpos, ref.data.qpos, "qpos")
    _close(fast.read_q(), ref.read_q(), "q")
    _close(fast.read_zeta(), ref.read_zeta(), "zeta")
    _close(fast.q_feedback, ref.q_feedback, "q_feedback")
    z = ref.read_zeta()
    fast.step_kernels.read(fast.data, z)  # type: ignore[union-attr]
    G, gdz = ref.G_and_Gdot(z)
    _close(fast.step_kernels.ws.G, G, "G")  # type: ignore[union-attr]
    _close(fast.step_kernels.ws.gdz, gdz, "Gdot zeta")  # type: ignore[union-attr]
    sf, sr = fast.starred(z), ref.starred(z)
    for a, b, what in ((sf.Q, sr.Q, "Q*"), (sf.B, sr.B, "B*"), (sf.CD, sr.CD, "C*zeta + D*")):
        _close(a, b, what)


NATIVE_CASES = {
    "paper_7_1_arm_ncs": {},
    "paper_7_1_arm_astolfi": {"arm.controller.restarts": 0},  # a chained law's kernel
    "feedback_7_1_arm": {  # a plan of 0.1 s, then corrections planned in Python (PLAN)
        "arm.controller.T": 0.1,
        "arm.controller.T_correct": 0.05,
        "arm.phi_target": 0.1,
        "arm.target_deg": [-9.0, -9.0, -9.0],
    },
    "hybrid_7_1_arm": {"arm.controller.x1_switch": 1.95, "governor.enabled": False},  # switch
    "iterative_7_1_arm_ncs": {  # a plan of 0.1 s, then a second one searched in Python
        "arm.controller.T": 0.1,
        "arm.phi_target": 0.1,
        "arm.target_deg": [-9.0, -9.0, -9.0],
        "governor.enabled": False,
    },
    "lit_7_1_arm_samson": {},  # a time-varying chained law's kernel
    "lit_7_1_arm_sampled_steering": {},  # a plan in Python at the first step (PLAN)
}


@pytest.mark.parametrize("name", NATIVE_CASES)
def test_the_native_path_is_bit_identical_to_the_per_step_kernels(name, monkeypatch):
    """Whole control steps in one compiled call (:mod:`nhmm.plants.mujoco.native.steps`) make the
    same calls in the same order as the per-step kernels: the same bits."""
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.steps import NativeSteps

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml").with_overrides(NATIVE_CASES[name])
    plant = make_plant("mujoco", sc)
    assert plant.why_not_native(build_controller(sc, "mujoco")) is None
    native = simulate(sc, plant="mujoco", duration=0.2, progress=False)
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    per_step = simulate(sc, plant="mujoco", duration=0.2, progress=False)
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque"):
        np.testing.assert_array_equal(getattr(native, field), getattr(per_step, field), field)
    assert native.extra["slip"] == per_step.extra["slip"]


def test_simulate_hands_a_capable_run_to_the_native_path_and_no_other(monkeypatch):
    """run.py's one loop gives each stretch to ``Plant.run_steps``: a run whose control
    step compiles goes natively (one compiled call per stretch: 0.3 s at 0.25 s a
    stretch and the start are 3 calls); with the compiled path off it keeps the Python
    loop (no call)."""
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.group import NativeGroup

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    calls = []
    advance = NativeGroup.advance
    monkeypatch.setattr(
        NativeGroup, "advance", lambda self, *a, **k: calls.append(1) or advance(self, *a, **k)
    )
    sc = load_scenario(bundled_scenario_dir() / "paper_7_1_arm_ncs.toml")
    assert simulate(sc, plant="mujoco", duration=0.3, progress=False).completed
    assert len(calls) == 3
    calls.clear()
    monkeypatch.setenv("NHMM_COMPILED", "0")
    assert simulate(sc, plant="mujoco", duration=0.05, progress=False).completed
    assert calls == []


def test_the_native_path_is_taken_and_its_layout_checked():
    """The C compiler reads mjData's layout from the wheel's headers; every offset agrees
    with the bindings' own views (capi._check), and the bench scenario steps natively."""
    from nhmm.plants.mujoco.native import capi

    lay = capi.layout()
    assert lay is not None, capi.WHY_NOT
    sc = load_scenario(bundled_scenario_dir() / "paper_7_1_arm_ncs.toml")
    plant = make_plant("mujoco", sc)
    assert isinstance(plant, MujocoPlant) and plant.step_kernels is not None
    ctrl = build_controller(sc, "mujoco")
    assert plant.step_kernels.fused(plant, ctrl) and plant.step_kernels.native is not None


def test_the_native_path_stops_a_run_as_the_reference_does(monkeypatch, tmp_path):
    """7.1 NCS with the platform 1 m off its circle tips the sprung chassis over
    (test_bad_input): the native path stops it at the same instant, with the same words."""
    text = (bundled_scenario_dir() / "paper_7_1_arm_ncs.toml").read_text()
    path = tmp_path / "lurch.toml"
    path.write_text(text.replace("start = [0.0, 0.0, 0.0]", "start = [0.0, -1.0, 0.0]"))
    sc = load_scenario(path)
    statuses = []
    for flag in ("1", "0"):
        monkeypatch.setenv("NHMM_COMPILED", flag)
        statuses.append(simulate(sc, plant="mujoco", duration=0.6, progress=False).status)
    assert "tipped over" in statuses[0]
    assert statuses[0] == statuses[1]


def test_without_a_c_compiler_the_run_says_so_once_and_runs_the_per_step_kernels(
    monkeypatch, tmp_path
):
    """No C compiler to read mjData's layout with (and no cached layout): one warning
    naming why, and the run goes on the per-step kernels, bit for bit the native result."""
    import warnings

    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native import steps as native

    sc = load_scenario(bundled_scenario_dir() / "paper_7_1_arm_ncs.toml")
    with_native = simulate(sc, plant="mujoco", duration=0.1, progress=False)
    monkeypatch.setattr(capi, "_CACHE", [])
    monkeypatch.setattr(capi, "WHY_NOT", [])
    monkeypatch.setattr(native, "_WARNED", [])
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # no cached layout
    monkeypatch.setenv("CC", "no-such-compiler")
    monkeypatch.setattr(capi.shutil, "which", lambda name: None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = simulate(sc, plant="mujoco", duration=0.1, progress=False)
        second = simulate(sc, plant="mujoco", duration=0.1, progress=False)
    said = [w for w in caught if "native path is unavailable" in str(w.message)]
    assert len(said) == 1 and "C compiler" in str(said[0].message)
    for res in (first, second):
        np.testing.assert_array_equal(res.q, with_native.q)
        np.testing.assert_array_equal(res.torque, with_native.torque)


def test_a_kernel_module_that_cannot_load_is_said_once(monkeypatch):
    """numba missing or unable to compile: a warning, and None (the reference path)."""
    import warnings

    from nhmm import compiled

    monkeypatch.setattr(compiled, "_LOADED", {})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert compiled.load("nhmm.no_such_kernels") is None
        assert compiled.load("nhmm.no_such_kernels") is None
    assert sum("compiled path could not load" in str(w.message) for w in caught) == 1
    assert compiled.load("nhmm.no_such_kernels", False) is None


def test_a_re_timed_controller_is_not_compiled(monkeypatch):
    """A fixed λ (``governor.lambda_fixed``) re-times the laws: its controller is a
    subclass, which the compiled laws do not know; the run takes the per-step kernels
    around the Python laws and matches the reference (it once took the native path and
    ran the laws un-timed)."""
    sc = load_scenario(bundled_scenario_dir() / "paper_7_1_arm_ncs.toml")
    sc = sc.with_overrides({"governor.lambda_fixed": 0.5})
    assert build_controller(sc, "mujoco").compiled_laws() is None
    runs = {}
    for flag in ("1", "0"):
        monkeypatch.setenv("NHMM_COMPILED", flag)
        runs[flag] = simulate(sc, plant="mujoco", duration=STEPS * 1e-3, progress=False)
    assert runs["1"].status == runs["0"].status and runs["1"].completed
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque"):
        _close(getattr(runs["1"], field), getattr(runs["0"], field), field)


def test_slip_record_is_float64_in_field_order():
    """The native path reads the slip record (arguments.SLIP) as float64 by position: its
    recorded tail is the LAST fields, then ``seen`` (native/loop.py, compiled/slip.py), so the
    record must hold only float64, packed, with LAST and ``seen`` at its end.
    """
    from nhmm.plants.mujoco.compiled import arguments as arg
    from nhmm.plants.mujoco.compiled.slip import LAST_LEN, slip_last

    assert all(arg.SLIP.fields[n][0] == np.float64 for n in arg.SLIP.names)
    assert arg.SLIP.itemsize == 8 * arg.SLIP_LEN
    assert arg.SLIP.names[arg.LAST_FROM :] == (*arg.LAST, "seen")
    acc = np.zeros(1, dtype=arg.SLIP)
    acc[0]["last_res"], acc[0]["seen"] = 0.25, 16.0  # measured, no contact rows seen
    tail = acc.view(np.float64)[arg.LAST_FROM :]
    assert len(tail) == LAST_LEN
    assert slip_last(tail) == {"constraint_residual": 0.25}
