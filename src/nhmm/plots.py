"""PNG plots of a run in the style of the paper's Figs 4–7 (headless, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from nhmm.controllers import build_platform
from nhmm.result import RunResult
from nhmm.state import Q
from nhmm.targets import platform_target_series


def plot_run(res: RunResult, out_dir: Path) -> list[Path]:
    """Write the run's plots into ``out_dir``; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    sc, t, q = res.scenario, res.t, res.q
    label = f"{sc.name} ({res.plant})"
    if sc.platform is not None:
        tgt = platform_target_series(sc, build_platform(sc), t)
        fig, ax = plt.subplots(figsize=(5.5, 5))
        ax.plot(q[:, Q.X], q[:, Q.Y], "-", lw=1.5, label="path")
        if np.ptp(tgt[:, 0]) + np.ptp(tgt[:, 1]) > 0:
            ax.plot(tgt[:, 0], tgt[:, 1], ":", color="k", lw=1, label="reference")
        ax.plot(q[0, Q.X], q[0, Q.Y], "o", color="tab:green", label="start")
        ax.plot(tgt[-1, 0], tgt[-1, 1], "x", color="tab:red", ms=9, label="target")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        ax.set_title(f"platform path: {label}", fontsize=9)
        written.append(save_figure(fig, out_dir / "xy.png"))

        fig, ax = plt.subplots(figsize=(6, 3.2))
        ax.plot(t, q[:, Q.THETA], lw=1.5)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("θ [rad]")
        ax.grid(True, alpha=0.3)
        ax.set_title(f"platform heading: {label}", fontsize=9)
        written.append(save_figure(fig, out_dir / "theta.png"))
    if sc.arm is not None:
        tgt = np.degrees(sc.arm.target_rad)
        fig, axes = plt.subplots(3, 1, figsize=(6, 6.5), sharex=True)
        for i, ax in enumerate(axes):
            ax.plot(t, np.degrees(q[:, Q.THETA1 + i]), lw=1.5)
            ax.axhline(tgt[i], color="k", ls=":", lw=1)
            ax.set_ylabel(f"θ{i + 1} [deg]")
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("t [s]")
        axes[0].set_title(f"joint angles: {label}", fontsize=9)
        written.append(save_figure(fig, out_dir / "joints.png"))
    return written


def save_figure(fig: plt.Figure, path: Path) -> Path:
    """Lay out, write (PNG, 110 dpi) and close a figure; returns ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
