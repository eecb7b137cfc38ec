"""The 7.1 arm laws on three plants, nominal and with the plant off the controllers' model.

Runs each bundled 7.1 scenario (NCS, smooth NCS, iterative NCS, NCS with
corrections, the Astolfi hybrid, Astolfi) for 60 s on the kinematic, ideal and
mujoco plants: nominal; with the plant's train ratios 1 % off the controllers'
(``perturbation.a2 = a3 = 1.01``); and with the gear trains half as stiff
(``perturbation.train_stiffness = 0.5``, mujoco only: the other plants have rigid
trains). For each it reports the largest joint error at 20 s and 60 s, the
largest over the 0.5 s before each (the correcting laws swing between their
0.5 s ticks), the status, peak torques and friction-cone use. The README's
table "Arm feedback on three plants" is this script's output
(``docs/arm_feedback_robustness.json``, ``docs/img/arm_feedback_mujoco.png``).

Run: ``.venv/bin/python benchmarks/arm_feedback_robustness.py`` (7.5 min on
2 cores; not part of ``make bench``); ``--plot-only`` redraws the figure from the JSON.
"""

from __future__ import annotations

import json
import sys
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import numpy as np

import nhmm
from nhmm.state import Q

ROOT = Path(__file__).resolve().parents[1]
LAWS = {
    "NCS (paper)": "paper_7_1_arm_ncs",
    "smooth NCS": "smooth_7_1_arm_ncs",
    "iterative NCS": "iterative_7_1_arm_ncs",
    "NCS + corrections": "feedback_7_1_arm",
    "Astolfi hybrid": "hybrid_7_1_arm",
    "Astolfi (paper)": "paper_7_1_arm_astolfi",
}
PERTURBATIONS: dict[str, dict[str, float]] = {
    "nominal": {},
    "ratios +1 %": {"perturbation.a2": 1.01, "perturbation.a3": 1.01},
    "trains x0.5 stiff": {"perturbation.train_stiffness": 0.5},
}
PLANTS = ("kinematic", "ideal", "mujoco")
DURATION = 60.0
TIMES = (20.0, 60.0)
WINDOW = 0.5


def one(job: tuple[str, str, str]) -> dict[str, Any]:
    law, plant, pert = job
    sc = nhmm.load_scenario(LAWS[law]).with_overrides({"duration": DURATION, **PERTURBATIONS[pert]})
    res = nhmm.simulate(sc, plant=plant)
    s = nhmm.summarize(res)
    target = np.array(sc.arm.target_rad) if sc.arm is not None else np.zeros(3)
    err = np.max(np.abs(res.q[:, Q.THETA1 : Q.THETA3 + 1] - target), axis=1)
    out: dict[str, Any] = {
        "law": law,
        "plant": plant,
        "perturbation": pert,
        "status": s["status"],
        "duration_s": s["duration_s"],
        "wall_s": round(res.wall_s, 1),
        "torque_max_abs": s.get("torque", {}).get("max_abs"),
        "wheel_friction_use_max": s.get("slip", {}).get("wheel_friction_use_max"),
        "gear_friction_use_max": s.get("slip", {}).get("gear_friction_use_max"),
    }
    for t in TIMES:
        i = int(np.searchsorted(res.t, t - 1e-9))
        if i < len(res.t):
            j = int(np.searchsorted(res.t, t - WINDOW - 1e-9))
            out[f"error_{t:g}s"] = float(err[i])
            out[f"error_max_{WINDOW:g}s_before_{t:g}s"] = float(np.max(err[j : i + 1]))
        else:
            out[f"error_{t:g}s"] = None
            out[f"error_max_{WINDOW:g}s_before_{t:g}s"] = None
    if plant == "mujoco" and pert == "nominal":  # per 0.5 s: the error at the tick, the max
        ticks = np.arange(WINDOW, res.t[-1] + 1e-9, WINDOW)
        idx = np.searchsorted(res.t, ticks - 1e-9)
        starts = np.searchsorted(res.t, ticks - WINDOW - 1e-9)
        out["series"] = {
            "t": ticks.tolist(),
            "at_tick": err[idx].tolist(),
            "window_max": [float(np.max(err[a : b + 1])) for a, b in zip(starts, idx, strict=True)],
        }
    print(f"{law:18s} {plant:9s} {pert:18s} {s['status'][:60]}", file=sys.stderr, flush=True)
    return out


def main() -> None:
    jobs = [
        (law, plant, pert)
        for law in LAWS
        for plant in PLANTS
        for pert in PERTURBATIONS
        if not (plant != "mujoco" and pert == "trains x0.5 stiff")
    ]
    with Pool(2) as pool:
        rows = pool.map(one, jobs, chunksize=1)
    out = ROOT / "docs" / "arm_feedback_robustness.json"
    out.write_text(json.dumps(rows, indent=1) + "\n")
    plot(rows, ROOT / "docs" / "img" / "arm_feedback_mujoco.png")
    print(table(rows))


def _fmt(v: float | None) -> str:
    return "—" if v is None else f"{v:.2g}"


def table(rows: list[dict[str, Any]]) -> str:
    """Markdown: per law and plant, the error at 20 s / 60 s for each perturbation."""
    head = "| law | plant | " + " | ".join(PERTURBATIONS) + " |"
    lines = [head, "|" + "---|" * (2 + len(PERTURBATIONS))]
    by = {(r["law"], r["plant"], r["perturbation"]): r for r in rows}
    for law in LAWS:
        for plant in PLANTS:
            cells = []
            for pert in PERTURBATIONS:
                r = by.get((law, plant, pert))
                if r is None:
                    cells.append("rigid")
                    continue
                cell = f"{_fmt(r['error_20s'])} / {_fmt(r['error_60s'])}"
                if not r["status"].startswith(("ok", "target not reached")):
                    cell += f" (stopped at {r['duration_s']:.3g} s)"
                cells.append(cell)
            lines.append(f"| {law} | {plant} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """Mujoco, nominal: per law the error at each 0.5 s tick (solid) and its max over the
    0.5 s before (dotted, same colour): the correcting laws land at ticks, swing between."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.8))
    for r in rows:
        s = r.get("series")
        if s is None:
            continue
        (line,) = ax.semilogy(s["t"], np.maximum(s["at_tick"], 1e-9), lw=1.2, label=r["law"])
        ax.semilogy(s["t"], np.maximum(s["window_max"], 1e-9), lw=0.8, ls=":", c=line.get_color())
    ax.axhline(2.5e-5, color="k", ls="--", lw=0.6)
    ax.text(0.3, 3e-5, "2.5e-5 rad", fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("max |θ − θ*| [rad]")
    ax.set_title(
        "7.1 arm on mujoco: at each 0.5 s tick (solid), max over the 0.5 s before (dotted)"
    )
    ax.legend(fontsize=8, ncol=2, loc="center right")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__" and "--plot-only" in sys.argv:
    plot(
        json.loads((ROOT / "docs" / "arm_feedback_robustness.json").read_text()),
        ROOT / "docs" / "img" / "arm_feedback_mujoco.png",
    )
elif __name__ == "__main__":
    main()
