"""``nhmm compare``: runs side by side — table, Fig 4/5-style plots, errors on a log scale.

:func:`compare` is the library call (``nhmm.compare``); the CLI uses it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.errors import NhmmError
from nhmm.outputs import write_json_atomic
from nhmm.result import RunResult
from nhmm.state import Q

PLANT_ORDER = ("kinematic", "ideal", "mujoco")


@dataclass
class Run:
    """A finished run on disk: its summary and logged arrays."""

    path: Path
    summary: dict[str, Any]
    arrays: dict[str, np.ndarray]
    tag: str = ""
    """Set by :func:`tag_duplicates` when another run has the same scenario and plant."""

    @property
    def plant_label(self) -> str:
        return f"{self.summary['plant']}, {self.tag}" if self.tag else self.summary["plant"]

    @property
    def label(self) -> str:
        return f"{self.summary['name']} ({self.plant_label})"


def tag_duplicates(runs: list[Run]) -> None:
    """Runs of the same scenario on the same plant (e.g. other settings) get their folder
    name as a tag, so that the table and the legends tell them apart."""
    seen: dict[tuple[str, str], int] = {}
    for r in runs:
        key = (r.summary["name"], r.summary["plant"])
        seen[key] = seen.get(key, 0) + 1
    for r in runs:
        if seen[(r.summary["name"], r.summary["plant"])] > 1:
            r.tag = r.path.name


def run_of(res: RunResult) -> Run:
    """A run held in memory (not yet on disk) as a :class:`Run`."""
    from nhmm.metrics import summarize
    from nhmm.outputs import run_errors

    arrays = {"t": res.t, "q": res.q, "zeta": res.zeta, "zeta_ref": res.zeta_ref}
    arrays.update({f"error_{k}": v for k, v in run_errors(res).items()})
    return Run(Path(f"{res.scenario.name}_{res.plant}"), summarize(res), arrays)


@dataclass
class Comparison:
    """What :func:`compare` found: the table rows, the table as text, the plots written."""

    rows: list[dict[str, Any]]
    text: str
    plots: list[Path]


def compare(items: Sequence[RunResult | Path | str], out_dir: Path | None = None) -> Comparison:
    """Compare runs: run folders (``nhmm run`` outputs) or :class:`RunResult` objects.

    Args:
        items: The runs.
        out_dir: Where to write ``compare.json`` and the plots (joints, paths, errors on a
            log scale over time); None writes nothing.
    """
    runs = [run_of(i) if isinstance(i, RunResult) else load_run(Path(i)) for i in items]
    rows = table(runs)
    plots: list[Path] = []
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        plots = plot(runs, out_dir) + plot_errors(runs, out_dir)
        listed = [str(r.path) for r in runs]
        write_json_atomic(out_dir / "compare.json", {"runs": listed, "table": rows})
    return Comparison(rows, format_table(rows), plots)


ERROR_PLOTS = {
    "arm": ("error_arm_max_joint_rad", "max joint error |θ − θ*| [rad]"),
    "platform": ("error_platform_position_m", "position error [m]"),
}


def plot_errors(runs: list[Run], out_dir: Path) -> list[Path]:
    """Each part's error to its target over time, log scale, every run on one figure
    (kinematic dotted): the 1e-3 rad differences open loop vs feedback are about."""
    from nhmm.plots import plt, save_figure

    tag_duplicates(runs)
    written = []
    for part, (key, ylabel) in ERROR_PLOTS.items():
        have = [r for r in runs if key in r.arrays]
        if not have:
            continue
        fig, ax = plt.subplots(figsize=(7, 4))
        for r in have:
            kin = r.summary["plant"] == "kinematic"
            err = np.maximum(np.abs(r.arrays[key]), 1e-16)  # log scale: rounding floor
            ax.semilogy(r.arrays["t"], err, ":" if kin else "-", lw=1.2, label=r.label)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        ax.set_title(f"{part}: error to the target (kinematic dotted)", fontsize=9)
        written.append(save_figure(fig, out_dir / f"errors_{part}.png"))
    return written


def load_run(path: Path) -> Run:
    s, a = path / "summary.json", path / "arrays.npz"
    if not (s.is_file() and a.is_file()):
        raise NhmmError(f"{path}: not a run folder (needs summary.json and arrays.npz)")
    with np.load(a) as z:
        arrays = {k: z[k] for k in z.files}
    return Run(path, json.loads(s.read_text()), arrays)


def table(runs: list[Run]) -> list[dict[str, Any]]:
    tag_duplicates(runs)
    rows = []
    for r in runs:
        s = r.summary
        err = s["errors"]
        tau = s.get("torque", {}).get("max_abs", {})
        slip = s.get("slip", {})
        rows.append(
            {
                "run": r.label,
                "status": s["status"] if len(s["status"]) < 40 else s["status"][:37] + "...",
                "final_arm_max_joint_rad": err.get("arm_max_joint_rad"),
                "final_platform_position_m": err.get("platform_position_m"),
                "drift_arm_max_joint_rad": s.get("drift", {}).get("arm_max_joint_rad"),
                "drift_platform_position_m": s.get("drift", {}).get("position_m"),
                "path_deviation_m": s.get("drift", {}).get("path_deviation_m"),
                "turns": s.get("turns", {}).get("total"),
                "lambda_min": s.get("governor", {}).get("lambda_min"),
                "max_abs_torque_Nm": max(tau.values()) if tau else None,
                "max_gear_slip_mps": slip.get("gear_tangential_max_mps"),
                "max_wheel_lateral_slip_mps": slip.get("platform_lateral_max_mps"),
                "max_wheel_friction_use": slip.get("wheel_friction_use_max"),
                "max_gear_friction_use": slip.get("gear_friction_use_max"),
                "max_train_deflection_rad": slip.get("train_deflection_max_rad"),
            }
        )
    return rows


def format_table(rows: list[dict[str, Any]]) -> str:
    if not rows:
        return ""
    cols = [c for c in rows[0] if any(r[c] is not None for r in rows)]

    def fmt(v: Any) -> str:
        if v is None:
            return "-"
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    widths = {c: max(len(c), *(len(fmt(r[c])) for r in rows)) for c in cols}
    lines = ["  ".join(c.ljust(widths[c]) for c in cols)]
    lines += ["  ".join(fmt(r[c]).ljust(widths[c]) for c in cols) for r in rows]
    return "\n".join(lines)


def plot(runs: list[Run], out_dir: Path) -> list[Path]:
    """Fig 4/5 style: per joint, the kinematic run dotted, every other plant solid; x-y paths
    (Fig 6/7); the governor's λ(t) of governed runs."""
    from nhmm.plots import plt, save_figure

    out_dir.mkdir(parents=True, exist_ok=True)
    tag_duplicates(runs)
    written = []
    by_name: dict[str, list[Run]] = {}
    for r in runs:
        by_name.setdefault(r.summary["name"], []).append(r)
    for name, group in by_name.items():
        group.sort(key=lambda r: PLANT_ORDER.index(r.summary["plant"]))
        has_arm = "theta1" in group[0].summary["final"]
        has_platform = "x" in group[0].summary["final"]
        if has_arm:
            fig, axes = plt.subplots(3, 1, figsize=(6.5, 7), sharex=True)
            for i, ax in enumerate(axes):
                for r in group:
                    t, q = r.arrays["t"], r.arrays["q"]
                    kin = r.summary["plant"] == "kinematic"
                    ax.plot(
                        t,
                        np.degrees(q[:, Q.THETA1 + i]),
                        ":" if kin else "-",
                        color="k" if kin else None,
                        lw=1.2 if kin else 1.5,
                        label=r.plant_label,
                    )
                ax.axhline(
                    np.degrees(group[0].summary["target"][f"theta{i + 1}"]), color="tab:red", lw=0.7
                )
                ax.set_ylabel(f"θ{i + 1} [deg]")
                ax.grid(alpha=0.3)
            axes[0].legend(fontsize=8)
            axes[0].set_title(f"{name}: kinematic (dotted) vs real (solid)", fontsize=9)
            axes[-1].set_xlabel("t [s]")
            written.append(save_figure(fig, out_dir / f"{name}_joints.png"))
        if has_platform:
            fig, ax = plt.subplots(figsize=(5.5, 5))
            for r in group:
                q = r.arrays["q"]
                kin = r.summary["plant"] == "kinematic"
                ax.plot(
                    q[:, Q.X],
                    q[:, Q.Y],
                    ":" if kin else "-",
                    color="k" if kin else None,
                    label=r.plant_label,
                )
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            ax.set_title(f"{name}: platform paths", fontsize=9)
            written.append(save_figure(fig, out_dir / f"{name}_xy.png"))
        governed = [r for r in group if "governor_lambda" in r.arrays]
        if governed:
            fig, ax = plt.subplots(figsize=(6.5, 3))
            for r in governed:
                ax.plot(r.arrays["t"], r.arrays["governor_lambda"], label=r.plant_label)
            ax.set_yscale("log")
            ax.set_xlabel("t [s]")
            ax.set_ylabel("λ")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
            ax.set_title(f"{name}: the governor's λ (the command is λ ζr)", fontsize=9)
            written.append(save_figure(fig, out_dir / f"{name}_lambda.png"))
    return written
