"""Profile the closed loop on the mujoco plant with pyinstrument (``make profile``).

Runs 2 s of 7.1 NCS (exact linearization, the full robot) and prints the call
tree with the time spent where; that is where the benchmark's
``closed_loop_ratio_to_raw`` goes.
"""

from __future__ import annotations

from pathlib import Path

from pyinstrument import Profiler

from nhmm.run import simulate
from nhmm.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")
    simulate(sc, plant="mujoco", duration=0.1, progress=False)  # warm up imports and caches
    profiler = Profiler(interval=0.0005)
    profiler.start()
    simulate(sc, plant="mujoco", duration=2.0, progress=False)
    profiler.stop()
    print(profiler.output_text(unicode=True, color=False, show_all=False))


if __name__ == "__main__":
    main()
