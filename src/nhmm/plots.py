"""PNG plots of a run in the style of the paper's Figs 4–7 (headless, Agg), and the two
figure styles every figure of nhmm is drawn in: ``screen`` (PNG) and ``paper`` (vector PDF
and SVG, one journal column wide, fonts embedded).
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from nhmm.controllers import build_platform
from nhmm.result import RunResult
from nhmm.state import Q
from nhmm.targets import platform_target_series

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def pyplot() -> Any:
    """``matplotlib.pyplot``, imported when nhmm first draws: Matplotlib is about 40 MiB
    of resident memory (docs/performance.md) that a process which only simulates (a
    study's workers, ``nhmm.simulate``) does not load. On the headless Agg backend, as
    nhmm has always drawn, unless pyplot already draws on a backend of the process's own
    (a notebook's: it is kept, and no figure of the user's is closed by a switch).
    """
    import sys

    import matplotlib

    resolved = getattr(matplotlib.rcParams, "_get_backend_or_none", lambda: None)
    if "matplotlib.pyplot" not in sys.modules or resolved() is None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_run(res: RunResult, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write the run's plots into ``out_dir``; returns their paths."""
    plt = pyplot()
    out_dir = Path(out_dir)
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


def save_figure(fig: Figure, path: Path) -> Path:
    """Lay out, write (PNG, 110 dpi) and close a figure; returns ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path


@dataclass(frozen=True)
class FigureStyle:
    """How a figure is sized and written.

    Attributes:
        name: ``"screen"`` or ``"paper"``.
        width_in: Figure width [in] (paper: one column of a two-column journal, 3.5 in).
        formats: File types written, by suffix.
        rc: Matplotlib settings while the figure is drawn and written.
    """

    name: str
    width_in: float
    formats: tuple[str, ...]
    rc: dict[str, Any] = field(default_factory=dict)


SCREEN = FigureStyle("screen", 7.0, ("png",), {"font.size": 9, "legend.fontsize": 8})
PAPER = FigureStyle(
    "paper",
    3.5,
    ("pdf", "svg"),
    {
        "pdf.fonttype": 42,  # TrueType fonts embedded whole (not Type 3): journals ask it
        "ps.fonttype": 42,
        "svg.fonttype": "path",  # glyphs as outlines: the SVG needs no font installed
        "font.size": 7,
        "axes.titlesize": 7,
        "axes.labelsize": 7,
        "legend.fontsize": 6,
        "xtick.labelsize": 6,
        "ytick.labelsize": 6,
        "lines.linewidth": 0.9,
        "axes.linewidth": 0.5,
        "grid.linewidth": 0.4,
    },
)
STYLES = {s.name: s for s in (SCREEN, PAPER)}
"""The figure styles by name (``--style``)."""


def figure_style(name: str) -> FigureStyle:
    """The style called ``name``; a clear error naming the styles there are."""
    from nhmm.errors import NhmmError

    if name not in STYLES:
        raise NhmmError(f"figure style {name!r}: unknown; styles are {', '.join(STYLES)}")
    return STYLES[name]


@contextmanager
def drawing(style: FigureStyle) -> Iterator[None]:
    """Draw (and write) figures inside this block to get the style's fonts and lines."""
    with pyplot().rc_context(cast(Any, style.rc)):
        yield


def panels_and_legend(
    style: FigureStyle, n: int, *, panel_aspect: float = 0.45, legend_rows: int = 1
) -> tuple[Figure, list[Any], Any]:
    """A figure of ``n`` panels one above the other (shared x), and below them a row that
    holds only the legend, so that the legend never covers a curve.

    Args:
        style: Sizes the figure: ``style.width_in`` wide.
        n: Panels.
        panel_aspect: Each panel's height over the figure's width.
        legend_rows: Lines of legend text the bottom row must hold.

    Returns:
        The figure, its panels (top first) and the legend row's axes (no frame, no ticks).
    """
    plt = pyplot()
    w = style.width_in
    panel_h = w * panel_aspect
    legend_h = 0.2 + legend_rows * plt.rcParams["legend.fontsize"] * 1.9 / 72  # [in]
    fig = plt.figure(figsize=(w, n * panel_h + legend_h), layout="constrained")
    gs = fig.add_gridspec(n + 1, 1, height_ratios=[panel_h] * n + [legend_h])
    axes: list[Any] = []
    for i in range(n):
        axes.append(fig.add_subplot(gs[i], sharex=axes[0] if axes else None))
    legend_ax = fig.add_subplot(gs[n])
    legend_ax.axis("off")
    return fig, axes, legend_ax


def legend_in(legend_ax: Any, axes: Sequence[Any], ncol: int = 1) -> None:
    """The legend of every labelled artist of ``axes``, drawn in ``legend_ax``: one entry
    per label (a curve drawn in several panels is named once); artists whose label starts
    with "_" have none.
    """
    handles: list[Any] = []
    labels: list[str] = []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    for ax in axes[:-1]:  # panels share x: its tick labels once, under the last
        ax.tick_params(labelbottom=False)
    if handles:
        legend_ax.legend(handles, labels, loc="upper center", ncol=ncol, frameon=False)


def save_styled(fig: Figure, stem: Path, style: FigureStyle) -> list[Path]:
    """Write a figure in each of the style's formats (``stem`` plus the suffix) and close
    it; returns the files. The figure keeps its size (no tight bounding box), so a paper
    figure is exactly one column wide.
    """
    plt = pyplot()
    out = []
    with plt.rc_context(cast(Any, style.rc)):
        for suffix in style.formats:
            path = stem.with_name(f"{stem.name}.{suffix}")
            fig.savefig(path, dpi=150 if suffix == "png" else None)
            out.append(path)
    plt.close(fig)
    return out
