"""Benchmarks (``make bench``): steps per second of the kinematic plant on the bundled scenarios.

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

from nhmm.run import simulate
from nhmm.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 5
SIM_S = 2.0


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
    out = {"machine": platform.machine(), "python": platform.python_version(), "scenarios": rows}
    (ROOT / "benchmarks" / "results.json").write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
