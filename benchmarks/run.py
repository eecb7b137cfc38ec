"""Benchmarks (``make bench``): steps per second of the plants.

- kinematic plant on each bundled scenario (2 s simulated);
- the full mobile manipulator in MuJoCo: raw ``mj_step`` against the mujoco
  plant's physics step (J̇q̇ compensation + slip metrics + servo), as a ratio.

Prints a table and writes ``benchmarks/results.json``. Figures are medians of
several repeats measured in one run; compare ratios, not absolute numbers
(the machines are shared).
"""

from __future__ import annotations

import json
import platform
import statistics
import time
from pathlib import Path

import mujoco
import numpy as np

from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts
from nhmm.plants.mujoco_plant import MujocoPlant
from nhmm.run import simulate
from nhmm.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 5
SIM_S = 2.0


def mujoco_rates(steps: int = 4000) -> dict[str, float]:
    """Median steps/s of raw mj_step and of the plant's physics step on the full robot."""
    plant = MujocoPlant(GearRatios(1.0, 1.0), Parts.BOTH)
    m, d = plant.model, plant.data
    q0 = np.zeros(8)
    rates = np.array([0.5, 0.5, 0.0, 0.2])  # motor rates [rad/s]
    raw, full = [], []
    for _ in range(REPEATS):
        plant.reset(q0)
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        raw.append(steps / (time.perf_counter() - t0))
        plant.reset(q0)
        t0 = time.perf_counter()
        for _ in range(steps):
            plant.physics_step(rates)
        full.append(steps / (time.perf_counter() - t0))
    r, f = statistics.median(raw), statistics.median(full)
    return {"raw_mj_step_per_s": r, "plant_step_per_s": f, "plant_time_ratio_to_raw": r / f}


def recording_overhead(tmp: Path) -> dict[str, float]:
    """Wall time with MCAP + Rerun recording (default 100 Hz) over the same run without."""
    from nhmm.recording.session import RecordOptions

    out = {}
    for plant, name, seconds in (
        ("kinematic", "paper_7_1_arm_ncs", 10.0),
        ("mujoco", "paper_7_1_arm_ncs", 5.0),
    ):
        sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
        ratios = []
        for _ in range(3):
            t0 = time.perf_counter()
            simulate(sc, plant=plant, duration=seconds, progress=False)
            bare = time.perf_counter() - t0
            t0 = time.perf_counter()
            simulate(
                sc,
                plant=plant,
                duration=seconds,
                progress=False,
                record_dir=tmp / plant,
                record=RecordOptions(),
            )
            ratios.append((time.perf_counter() - t0) / bare)
        out[f"recording_overhead_ratio_{plant}"] = statistics.median(ratios)
    return out


def main() -> None:
    rows = {}
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        sc = load_scenario(path)
        rates = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            res = simulate(sc, duration=SIM_S, progress=False)
            rates.append(res.steps / (time.perf_counter() - t0))
        rows[sc.name] = {"kinematic_steps_per_s": statistics.median(rates), "dt_s": res.dt}
    width = max(len(n) for n in rows)
    print(f"{'scenario'.ljust(width)}  kinematic steps/s (median of {REPEATS})")
    for name, r in rows.items():
        print(f"{name.ljust(width)}  {r['kinematic_steps_per_s']:12.0f}")
    mj = mujoco_rates()
    print(
        f"full robot: raw mj_step {mj['raw_mj_step_per_s']:.0f} steps/s, mujoco plant step "
        f"{mj['plant_step_per_s']:.0f} steps/s: plant/raw time ratio "
        f"{mj['plant_time_ratio_to_raw']:.2f}"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        rec = recording_overhead(Path(tmp))
    for k, v in rec.items():
        print(f"{k}: {v:.3f} (with / without recording, wall time, median of 3)")
    out = {
        "recording": rec,
        "machine": platform.machine(),
        "python": platform.python_version(),
        "scenarios": rows,
        "mujoco_full_robot": mj,
    }
    (ROOT / "benchmarks" / "results.json").write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
