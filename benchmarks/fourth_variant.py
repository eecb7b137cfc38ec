"""What the compiled law without the native path is worth (issue 25's "fourth variant").

Where the native path cannot load (no C compiler to read mjData's layout with), a control
step whose laws compile runs :meth:`StepKernels.fused_control` between the per-step
kernels. Without it the same step would run the per-step kernels around the Python law
(:meth:`StepKernels.control`). Two started plants of one scenario, the native path off,
one of them with ``fused`` off; blocks of 100 control steps alternated A, B, A, B (30
pairs, so load on the machine falls on both alike); the median of the pair ratios, and
whether the two trajectories stayed bit-identical.

    .venv/bin/python benchmarks/fourth_variant.py [scenario]   # default paper_7_1_arm_ncs
"""

from __future__ import annotations

import sys
import time

import numpy as np

import nhmm.plants.mujoco.native.steps as steps_mod
from nhmm.bundled import bundled_scenario_dir
from nhmm.controllers import build_controller
from nhmm.plants import make_plant
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.run_plan import plan_steps, start
from nhmm.scenario import load_scenario

PAIRS, BLOCK = 30, 100


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "paper_7_1_arm_ncs"
    steps_mod.NativeSteps.of = classmethod(lambda cls, plants: None)  # type: ignore[method-assign, assignment]
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml")

    def make(fourth: bool) -> tuple[MujocoPlant, object, float]:
        ctrl = build_controller(sc, "mujoco")
        plant = make_plant("mujoco", sc)
        assert isinstance(plant, MujocoPlant) and plant.step_kernels is not None
        dt = plan_steps(sc, ctrl, "mujoco", None)[0]
        start(sc, "mujoco", ctrl, plant, dt)
        if not fourth:
            plant.step_kernels.fused = lambda p, c: False  # type: ignore[method-assign]
        return plant, ctrl, dt

    a, b = make(True), make(False)

    def block(run: tuple[MujocoPlant, object, float]) -> float:
        plant, ctrl, dt = run
        t0 = time.perf_counter()
        for _ in range(BLOCK):
            plant.step(ctrl, dt)  # type: ignore[arg-type]
        return (time.perf_counter() - t0) / BLOCK * 1e6

    block(a), block(b)
    ra, rb = [], []
    for _ in range(PAIRS):
        ra.append(block(a))
        rb.append(block(b))
    r = np.array(rb) / np.array(ra)
    print(
        f"{name}: per control step, with it {np.median(ra):.1f} us, without it "
        f"{np.median(rb):.1f} us; ratio without/with: median {np.median(r):.3f} (quartiles "
        f"{np.percentile(r, 25):.3f}..{np.percentile(r, 75):.3f}; {PAIRS} pairs of {BLOCK} steps)"
    )
    print("trajectories bit-identical:", bool(np.array_equal(a[0].q, b[0].q)))


if __name__ == "__main__":
    main()
