"""The kinematic plant's native path against its Python loop: run-loop wall, interleaved.

Runs a bundled scenario on the kinematic plant for ``seconds`` of simulated time, the
Python loop (:meth:`nhmm.plants.base.Plant.run_steps`) and the native path
(:meth:`nhmm.plants.kinematic.KinematicPlant.run_steps`) in turn, ``pairs`` times after
one warm-up run of each (the kernels load), and prints each wall (``RunResult.wall_s``,
the run loop only) and the ratio Python / native: median, min and max over the pairs.

    nice -n 5 .venv/bin/python benchmarks/kinematic_native.py paper_7_2_platform_zhang_hirschorn 2 5
    nice -n 5 .venv/bin/python benchmarks/kinematic_native.py lit_7_2_platform_samson 20 5
"""

from __future__ import annotations

import statistics
import sys

from nhmm.bundled import bundled_scenario_dir
from nhmm.plants.base import Plant
from nhmm.plants.kinematic import KinematicPlant
from nhmm.run import simulate
from nhmm.scenario import load_scenario

NATIVE = KinematicPlant.run_steps


def wall(name: str, seconds: float, native: bool) -> float:
    """The run loop's wall [s] of one run of bundled scenario ``name``."""
    KinematicPlant.run_steps = NATIVE if native else Plant.run_steps  # type: ignore[method-assign]
    sc = load_scenario(bundled_scenario_dir() / f"{name}.toml")
    result = simulate(sc, plant="kinematic", duration=seconds, progress=False)
    if not result.completed:
        raise SystemExit(f"{name}: {result.outcome}")
    return result.wall_s


def main() -> None:
    """Print the walls and the ratio of ``argv``'s scenario, seconds and pairs."""
    name, seconds, pairs = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    wall(name, min(seconds, 0.01), True)
    wall(name, min(seconds, 0.01), False)
    walls: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(pairs):
        for native in (False, True):
            walls[native].append(wall(name, seconds, native))
    ratios = [p / n for p, n in zip(walls[False], walls[True], strict=True)]
    print(f"{name}, {seconds} s: python {[round(w, 3) for w in walls[False]]} s, "
          f"native {[round(w, 4) for w in walls[True]]} s")  # fmt: skip
    print(f"ratio python/native: median {statistics.median(ratios):.1f}, "
          f"min {min(ratios):.1f}, max {max(ratios):.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
