"""Every bundled scenario gives the numbers it gave before a refactor, on every plant.

``tests/data/behaviour_baseline.json`` holds the scalars of ``summary.json``
(wall time aside) of a short run (``DURATION``) of each bundled scenario on
the kinematic, ideal and mujoco plants, recorded before the mujoco plant was
split into a package (round 3, issue 11). A refactor must reproduce them to
rounding (relative 1e-12; in practice they are bit-identical). Re-record only
for a change that is meant to move the numbers, and say so in the commit.
Last recorded (issue 12) on the compiled path, the default: against the reference path
(``NHMM_COMPILED=0``) the mujoco numbers differ by rounding carried through 1.5 s of
contacts, at most 4.8e-9 relative (the chaotic Astolfi arm; 1e-12 to 5e-10 elsewhere,
slip residuals the most), kinematic numbers not at all, ideal ones by 6e-16:

    .venv/bin/python tests/test_behaviour_unchanged.py --record
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
BASELINE = HERE / "data" / "behaviour_baseline.json"
DURATION = 1.5
"""Simulated time of each run [s]; Zhang–Hirschorn on the ideal plant (dt = 1e-5 s,
dynamics at every RK4 stage) runs 0.2 s so that the test stays short."""
SHORT = {("paper_7_2_platform_zhang_hirschorn", "ideal"): 0.2}
PLANTS = ("kinematic", "ideal", "mujoco")
SKIP = {"wall_s"}


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if k in SKIP:
            continue
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        elif isinstance(v, bool | int | float | str) or v is None:
            out[key] = v
    return out


def summary_of(name: str, plant: str) -> dict:
    sys.path.insert(0, str(HERE))
    from conftest import SCENARIOS
    from nhmm.metrics import summarize
    from nhmm.run import simulate
    from nhmm.scenario import load_scenario

    sc = load_scenario(SCENARIOS / f"{name}.toml")
    try:
        res = simulate(sc, plant=plant, duration=SHORT.get((name, plant), DURATION), progress=False)
    except Exception as err:  # a scenario a plant refuses: that refusal is the behaviour
        return {"refused": f"{type(err).__name__}: {err}"}
    return flatten(summarize(res))


def cases():
    return [
        (p.stem, plant)
        for p in sorted((HERE.parent / "scenarios").glob("*.toml"))
        for plant in PLANTS
    ]


@pytest.mark.parametrize(("name", "plant"), cases())
def test_summary_numbers_unchanged(name, plant):
    base = json.loads(BASELINE.read_text())[f"{name}/{plant}"]
    now = summary_of(name, plant)
    assert set(now) == set(base)
    for key, want in base.items():
        got = now[key]
        if isinstance(want, float) and isinstance(got, float):
            assert math.isclose(got, want, rel_tol=1e-12, abs_tol=1e-300), (key, got, want)
        else:
            assert got == want, key


if __name__ == "__main__" and "--record" in sys.argv:
    data = {f"{n}/{p}": summary_of(n, p) for n, p in cases()}
    BASELINE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {BASELINE} ({len(data)} runs)")
