"""What bounds ``recording_overhead_ratio``: the recorders' CPU time per frame against the
closed loop's CPU time per frame interval, each measured as process CPU time (every
thread: Rerun's own encoder and file threads too), so that waiting for a busy core does
not count.

The recorders run on a thread of their own (``nhmm.recording.writer_thread``). With a
core free for them, the run's wall time barely moves (``recording_overhead_ratio`` near
1); with none free, the run pays their CPU time in full. The second bound is

    1 + (MCAP + Rerun CPU per frame) / (closed-loop CPU per 1 / rate_hz simulated),

printed as ``no_free_core_ratio``; ``make bench``'s wall ratio falls between 1 and it,
by how busy the machine's cores are. REPEATS interleaved repeats, medians (min-max).
Drawing a native run's frames from its logged rows (``RecordingSession._frames_of``, on
the same thread) is not counted: the bound is a lower one.

    .venv/bin/python benchmarks/recording_cost.py
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mcap_encoding import frames_of_a_run, write_nhmm

from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.recording.frames import scene_geometry
from nhmm.recording.rerun_writer import RerunRecorder
from nhmm.run import simulate
from nhmm.scenario import load_scenario

REPEATS = 5
RUN_S = 5.0
"""Simulated seconds of the recorded run whose frames are written."""
LOOP_S = 20.0
"""The loop's CPU time is that of a 2·LOOP_S run less a LOOP_S one: building the model
varies by 0.1–0.4 s of CPU between runs, so the difference must be longer than that."""
ROOT = Path(__file__).resolve().parents[1]


def cpu(fn) -> float:  # type: ignore[no-untyped-def]
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def main() -> None:
    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")
    rate = sc.record.rate_hz
    frames = frames_of_a_run(RUN_S)
    robot = MujocoPlant(GearRatios(1.0, 1.0), Parts.BOTH)
    scene = scene_geometry(robot.model)

    def loop(seconds: float) -> None:
        simulate(sc, plant="mujoco", duration=seconds, progress=False)

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)

        def mcap() -> None:  # mcap_encoding's writer of these frames, its own timing unused
            write_nhmm(frames, d / "run.mcap", scene, {"scenario": {"name": sc.name}})

        def rerun() -> None:
            rec = RerunRecorder(
                d / "run.rrd", scene, name=sc.name, properties={}, has_platform=True, has_arm=True
            )
            for f in frames:
                rec.write(f)
            rec.close()

        loop(0.5)  # warm: compile, caches
        got: dict[str, list[float]] = {"loop": [], "mcap": [], "rerun": []}
        for _ in range(REPEATS):
            got["loop"].append(cpu(lambda: loop(2 * LOOP_S)) - cpu(lambda: loop(LOOP_S)))
            got["mcap"].append(cpu(mcap))
            got["rerun"].append(cpu(rerun))
    n = len(frames)
    per_frame = {
        "loop": [c / (LOOP_S * rate) * 1e6 for c in got["loop"]],
        "mcap": [c / n * 1e6 for c in got["mcap"]],
        "rerun": [c / n * 1e6 for c in got["rerun"]],
    }
    bound = [1 + (m + r) / lp for lp, m, r in zip(*per_frame.values(), strict=True)]
    print(f"frames {n}, record rate {rate:g} Hz")
    for k, label in (
        ("loop", "closed loop, CPU µs per frame interval"),
        ("mcap", "MCAP writer, CPU µs per frame"),
        ("rerun", "Rerun recorder, CPU µs per frame"),
    ):
        v = per_frame[k]
        print(f"{label:42s} {statistics.median(v):8.1f} ({min(v):.1f}-{max(v):.1f})")
    lo, hi = min(bound), max(bound)
    print(f"{'no_free_core_ratio':42s} {statistics.median(bound):8.3f} ({lo:.3f}-{hi:.3f})")


if __name__ == "__main__":
    main()
