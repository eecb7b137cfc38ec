"""The paths of a study's median start: every law's run from it, simulated again (the
results table holds summaries, not trajectories) and drawn one panel per plant.

The median start is the sample whose task is the median one by size: the platform's start
distance ‖(x, y)‖ to its target, or the arm's largest joint move max |θ*_i − θ_i(0)|
(the varied ``platform.start`` / ``arm.start_deg`` and ``arm.target_deg``; with neither
varied, sample 0). Its runs are saved as ``paths/<run_id>.npz`` (``t``, ``q``) in the
study folder by :func:`record_paths` (``nhmm study report --record-paths``); the
figure is drawn from whichever of them are there.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.state import Q


def _size(run: dict[str, Any]) -> float:
    p = run["params"]
    if "platform.start" in p:
        return float(np.hypot(*np.asarray(p["platform.start"], dtype=float)[:2]))
    if "arm.start_deg" in p and "arm.target_deg" in p:
        a, b = (np.asarray(p[k], dtype=float) for k in ("arm.start_deg", "arm.target_deg"))
        return float(np.max(np.abs(b - a)))
    return 0.0


def median_sample(plan: dict[str, Any]) -> int:
    """The sample of the median task size (plan.json's runs; ties: the lower sample)."""
    sizes = {int(r["sample"]): _size(r) for r in plan["runs"]}
    order = sorted(sizes, key=lambda s: (sizes[s], s))
    return order[(len(order) - 1) // 2]


def record_paths(out: Path) -> list[Path]:
    """Simulate the median start's runs that the table has completed (a failed run has no
    whole path) and whose path is not saved yet; returns the files written
    (``paths/<run_id>.npz``).
    """
    from nhmm.run import simulate
    from nhmm.study.results import Results, read_plan
    from nhmm.study.spec import load_study

    plan = read_plan(out)
    s = median_sample(plan)
    done = {r["run_id"] for r in Results(out).rows() if not r["failed"]}  # completed runs
    study = load_study(out / "study.toml")
    dest = out / "paths"
    dest.mkdir(exist_ok=True)
    written = []
    for run in study.runs:
        path = dest / f"{run.run_id}.npz"
        if run.sample != s or run.run_id not in done or path.is_file():
            continue
        res = simulate(study.scenario_of(run), plant=run.plant, progress=False)
        np.savez_compressed(path, t=res.t, q=res.q)
        written.append(path)
    return written


def _arm_targets_deg(out: Path, runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The arm's target [deg] of each run of plan.json, by run id: its varied
    ``arm.target_deg``, else its scenario's (a study that does not vary it, as the
    coupling study; the study file is then loaded once).
    """
    targets = {
        r["run_id"]: r["params"]["arm.target_deg"] for r in runs if "arm.target_deg" in r["params"]
    }
    rest = {r["run_id"] for r in runs} - set(targets)
    if rest:
        from nhmm.study.spec import load_study

        study = load_study(out / "study.toml")
        for planned in study.runs:
            if planned.run_id in rest:
                arm = study.scenario_of(planned).arm
                assert arm is not None  # an arm path is drawn for a study of the arm
                targets[planned.run_id] = arm.target_deg
    return targets


def paths_figure(out: Path, part: str, style: Any) -> Any | None:
    """The median start's paths, one panel per plant (platform: x–y; arm: the largest joint
    error |θ_i − θ*_i| against time, log scale); None when no path is saved.
    """
    from nhmm.plots import drawing
    from nhmm.study.results import read_plan

    plan = read_plan(out)
    s = median_sample(plan)
    runs = [r for r in plan["runs"] if int(r["sample"]) == s]
    saved = [(r, out / "paths" / f"{r['run_id']}.npz") for r in runs]
    saved = [(r, p) for r, p in saved if p.is_file()]
    if not saved:
        return None
    import matplotlib.pyplot as plt

    plants = list(dict.fromkeys(r["plant"] for r, _ in saved))
    targets = _arm_targets_deg(out, [r for r, _ in saved]) if part != "platform" else {}
    with drawing(style):
        w = style.width_in
        fig, axes = plt.subplots(
            1, len(plants), figsize=(w, 0.75 * w), squeeze=False, layout="constrained"
        )
        for ax, plant in zip(axes[0], plants, strict=True):
            for r, p in saved:
                if r["plant"] != plant:
                    continue
                d = np.load(p)
                t, q = d["t"], d["q"]
                if part == "platform":
                    ax.plot(q[:, Q.X], q[:, Q.Y], lw=1, label=r["law"])
                else:
                    tgt = np.radians(np.asarray(targets[r["run_id"]], dtype=float))
                    err = np.max(np.abs(q[:, Q.THETA1 : Q.THETA3 + 1] - tgt), axis=1)
                    ax.semilogy(t, np.maximum(err, 1e-12), lw=1, label=r["law"])
            if part == "platform":
                ax.plot(0, 0, "x", color="k", ms=8)
                ax.set_xlabel("x [m]")
                ax.set_ylabel("y [m]")
                ax.set_aspect("equal", adjustable="datalim")
            else:
                ax.set_xlabel("t [s]")
                ax.set_ylabel("max |θi − θi*| [rad]")
            ax.grid(True, alpha=0.3)
            ax.set_title(f"{plant}, sample {s}: {json.dumps(runs[0]['params'])[:60]}", fontsize=7)
            ax.legend(fontsize=6)
    return fig


__all__ = ["median_sample", "paths_figure", "record_paths"]
