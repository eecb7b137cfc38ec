"""The governor's rate choice in compiled code (:mod:`nhmm.plants.mujoco.native.govern`)
against the Python governor (:meth:`.Governing.torque`) at the same steps.

Both run the same search (:mod:`nhmm.plants.mujoco.governor.search`, the
:mod:`nhmm.control.retiming` functions) on the same exact solves; they differ in the
rounding of the torque line τ₀ + λ̇ τ₁ (the compiled exact linearization against NumPy's,
about 1e-15 relative a step, ``tests/test_compiled.py``). The exact linearization damps a
state error at Km, so those roundings stay at the 1e-13 scale over seconds (measured: at
most 2.6e-13 in q over 5 s of Zhang–Hirschorn's slow start, every step searched). One
search that took another branch (another regula falsi end, holding against growing) moves
λ̇ by 1e-3 or more and q by far more than 1e-9 within the next second. So q, ζ and the
governor's (λ, s, λ̇) must agree within 1e-9: the same decisions at every step.
"""

import numpy as np
import pytest

from nhmm.bundled import bundled_scenario_dir
from nhmm.plants.mujoco.governor import governing
from nhmm.plants.mujoco.native.group import NativeGroup
from nhmm.run import simulate
from nhmm.scenario import load_scenario

CASES = {
    # braking ahead of every stage edge: most steps searched
    "lit_7_2_platform_sampled_steering": 1.5,
    # the paper's gains: λ(0) = 0.024, every step of the first 1.9 s searched
    "paper_7_2_platform_zhang_hirschorn": 1.0,
    # λ < 1 stretches
    "lit_7_2_platform_homogeneous": 1.5,
    # the arm alone on the clock (gear contacts only), its plans made in Python
    "hybrid_7_1_arm": 1.0,
    "lit_7_1_arm_sinusoidal": 1.5,
}
TOL = 1e-9
"""Agreement of the two rate choices (module doc)."""


@pytest.mark.parametrize("name", CASES)
def test_the_compiled_rate_choice_is_the_python_governors(name, monkeypatch):
    from nhmm.plants.mujoco.native import capi

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml")
    searched = []
    torque = governing.Governing.torque
    monkeypatch.setattr(
        governing.Governing, "torque", lambda self, *a: searched.append(1) or torque(self, *a)
    )
    handed = []
    govern = NativeGroup.govern
    monkeypatch.setattr(NativeGroup, "govern", lambda self, j: handed.append(1) or govern(self, j))
    compiled = simulate(sc, plant="mujoco", duration=CASES[name], progress=False)
    n_compiled, n_planned = len(searched), len(handed)
    searched.clear()
    monkeypatch.setattr(NativeGroup, "rate_choice", False)
    python = simulate(sc, plant="mujoco", duration=CASES[name], progress=False)
    # the Python governor ran only at the steps a plan was due (made in Python)
    assert n_compiled == n_planned < len(searched)
    assert compiled.status == python.status and compiled.steps == python.steps
    for field in ("q", "zeta", "torque", "governor"):
        a, b = getattr(compiled, field), getattr(python, field)
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL * max(1.0, np.nanmax(np.abs(b))))
