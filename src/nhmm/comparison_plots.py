"""The figures of ``nhmm compare``: each part's error to its target over time on a log
scale (the figure a paper prints: open loop against feedback), Fig 4/5-style joints, x-y
paths and the governor's λ(t).

Every figure is drawn in a :class:`nhmm.plots.FigureStyle` (``screen``: PNG; ``paper``:
PDF and SVG one column wide). Legends sit in a row of their own below the panels and
name only what is drawn: a curve drawn twice (two runs with the same error, e.g. the
platform of two runs that differ only in the arm's law) is drawn once, labelled with
both runs ("A = B", or "A ≈ B" where their log10 differ by at most
:data:`SAME_CURVE_LOG10`). A law's events (summary.json ``events``: when a correcting law
started each correction, when its first plan ended) are ticks along the bottom of the
error panel in the run's colour (:func:`event_rugs`), each kind named in the legend.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm.plots import SCREEN, FigureStyle, drawing, legend_in, panels_and_legend, save_styled
from nhmm.state import Q

if TYPE_CHECKING:
    from nhmm.comparison import Run

PLANT_ORDER = ("kinematic", "ideal", "mujoco")
"""The plants in the order of the table and the legends."""

ERROR_PANELS = {
    "arm": (("arm_max_joint_rad", "max joint error |θ − θ*| [rad]"),),
    "platform": (
        ("platform_position_m", "position error [m]"),
        ("platform_heading_rad", "heading error [rad]"),
    ),
}
"""Per part, its error figure's panels: (summary.json error key, axis label)."""

BAND_S = 0.5
"""Width [s] of the centred rolling window whose min–max band is shaded under a curve
(at most a twentieth of the runs' span, so that a short run's band still shows)."""

LOG_FLOOR = 1e-16
"""Errors below this are drawn at it (a log axis has no 0; rounding leaves ~1e-16)."""


def rolling_band(t: np.ndarray, err: np.ndarray, width_s: float = BAND_S) -> tuple[Any, Any]:
    """The min and max of ``err`` over a centred window of ``width_s`` around each sample
    (shape (N,) each; the window is cut at the ends of the log).
    """
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    dt = float(np.median(np.diff(t))) if len(t) > 1 else width_s
    n = max(1, round(width_s / dt))
    return minimum_filter1d(err, n, mode="nearest"), maximum_filter1d(err, n, mode="nearest")


SAME_CURVE_LOG10 = 1e-3
"""Two error curves whose log10 differ by at most this at every sample (0.23 %) are drawn
once: on a log axis of several decades that is far below a line's width. (The platform of
the 7.1 open loop and feedback runs differs by 1.7e-4 at most: the arm's law barely moves
the chassis.)"""


def _log_err(r: Run, key: str) -> np.ndarray:
    return np.log10(np.maximum(np.abs(r.arrays[f"error_{key}"]), LOG_FLOOR))


def _same_curves(runs: list[Run], key: str) -> list[list[Run]]:
    """The runs that have error ``key``, grouped where their curves coincide
    (:data:`SAME_CURVE_LOG10`).
    """
    groups: list[list[Run]] = []
    for r in runs:
        if f"error_{key}" not in r.arrays:
            continue
        for g in groups:
            a, b = g[0].arrays, r.arrays
            if np.array_equal(a["t"], b["t"]) and np.all(
                np.abs(_log_err(g[0], key) - _log_err(r, key)) <= SAME_CURVE_LOG10
            ):
                g.append(r)
                break
        else:
            groups.append([r])
    return groups


def _window_note(run: Run, key: str, unit: str) -> tuple[str, float | None]:
    """A run's hold-window figures for ``key`` (summary.json ``window``) as legend text,
    and where the window starts [s]; empty and None for a run without them.
    """
    w = run.summary.get("window", {}).get(key)
    if not w or w.get("max") is None:
        return "", None
    nb = "\u00a0"  # no line break between a name and its value
    note = (
        f"; t{nb}≥{nb}{w['start_s']:.3g}{nb}s: max{nb}{w['max']:.2g}, RMS{nb}{w['rms']:.2g}, "
        f"median{nb}{w['median']:.2g}{nb}{unit}"
    )
    return note, float(w["start_s"])


def _curve_label(group: list[Run], key: str, ylabel: str, style: FigureStyle) -> str:
    """The legend text of one curve: the runs it stands for and its window figures,
    wrapped so that a line fits the figure's width.
    """
    unit = ylabel[ylabel.rindex("[") + 1 : -1]
    exact = all(
        np.array_equal(group[0].arrays[f"error_{key}"], g.arrays[f"error_{key}"]) for g in group
    )
    text = (" = " if exact else " ≈ ").join(g.label for g in group)
    return _wrapped(text + _window_note(group[0], key, unit)[0], style)


def _wrapped(text: str, style: FigureStyle) -> str:
    """Legend text wrapped so that a line fits the figure's width."""
    import textwrap

    import matplotlib.pyplot as plt

    chars = int(style.width_in * 72 / (0.6 * float(plt.rcParams["legend.fontsize"]))) - 8
    return "\n".join(textwrap.wrap(text, max(chars, 20), subsequent_indent="  "))


RUG_HEIGHT = 0.06
"""Height of an event's tick (fraction of the panel); a one-off event (a plan's end, a
hand-over) is drawn :data:`RUG_ONCE` times taller, so that it stands out of the rug."""
RUG_ONCE = 2.5


def event_rugs(
    group: list[Run], part: str, style: FigureStyle = SCREEN
) -> list[tuple[list[float], bool, str]]:
    """The events of ``part``'s law in each run of one curve (summary.json ``events``, e.g.
    when each correction started): (instants [s], one-off, legend text) per run and kind.
    """
    from nhmm.control.base import EVENT_NAMES

    out = []
    for run in group:
        for kind, ts in run.summary.get("events", {}).get(part, {}).items():
            if not ts:
                continue
            what = EVENT_NAMES.get(kind, kind.removesuffix("_s").replace("_", " "))
            at = f"at t = {ts[0]:.3g} s" if len(ts) == 1 else f"{len(ts)} times"
            out.append((ts, len(ts) == 1, _wrapped(f"{run.label}: {what} ({at})", style)))
    return out


def error_figures(runs: list[Run], style: FigureStyle = SCREEN) -> list[tuple[str, Any]]:
    """Per part present, the figure of its errors over time (not written): each distinct
    curve once, a shaded min–max band over :data:`BAND_S`, the hold window's figures in
    the legend and its start marked, the laws' events as ticks (:func:`event_rugs`, on the
    part's first panel). Returns (file stem, figure) pairs.
    """
    import matplotlib.pyplot as plt

    out = []
    with drawing(style):
        for part, panels in ERROR_PANELS.items():
            present = [(k, lab) for k, lab in panels if _same_curves(runs, k)]
            if not present:
                continue
            labels = {  # each curve's legend text, wrapped to the figure's width
                key: [_curve_label(g, key, lab, style) for g in _same_curves(runs, key)]
                for key, lab in present
            }
            rugs = [event_rugs(g, part, style) for g in _same_curves(runs, present[0][0])]
            texts = [lab for v in labels.values() for lab in v] + [e[2] for r in rugs for e in r]
            rows = sum(lab.count("\n") + 1 for lab in texts) + 1
            fig, axes, legend_ax = panels_and_legend(style, len(present), legend_rows=rows)
            colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
            span = max(float(r.arrays["t"][-1] - r.arrays["t"][0]) for r in runs)
            band_s = min(BAND_S, span / 20) if span > 0 else BAND_S
            for ax, (key, ylabel) in zip(axes, present, strict=True):
                unit = ylabel[ylabel.rindex("[") + 1 : -1]
                starts: set[float] = set()
                for i, group in enumerate(_same_curves(runs, key)):
                    r = group[0]
                    t = r.arrays["t"]
                    err = np.maximum(np.abs(r.arrays[f"error_{key}"]), LOG_FLOOR)
                    kin = r.summary["plant"] == "kinematic"
                    start = _window_note(r, key, unit)[1]
                    if start is not None:
                        starts.add(start)
                    lo, hi = rolling_band(t, err, band_s)
                    color = colors[i % len(colors)]
                    ax.fill_between(t, lo, hi, color=color, alpha=0.25, lw=0)
                    label = labels[key][i]
                    ax.plot(t, err, ":" if kin else "-", color=color, lw=0.8, label=label)
                    for ts, once, text in rugs[i] if key == present[0][0] else ():
                        h = RUG_HEIGHT * (RUG_ONCE if once else 1.0)
                        row = sum(1 for g in rugs[:i] if g)  # a row per curve with events
                        y0 = RUG_HEIGHT * RUG_ONCE * row
                        ax.vlines(
                            ts,
                            y0,
                            y0 + h,
                            transform=ax.get_xaxis_transform(),
                            color=color,
                            lw=2.0 if once else 1.0,
                            label=text,
                        )
                for j, s in enumerate(sorted(starts)):
                    ax.axvline(s, color="0.4", ls="--", lw=0.7, label=None if j else "window start")
                ax.set_yscale("log")
                ax.set_ylabel(ylabel)
                ax.grid(alpha=0.3, which="both")
            axes[-1].set_xlabel("t [s]")
            axes[0].set_title(f"{part}: error to the target (shaded: min–max over {band_s:.3g} s)")
            legend_in(legend_ax, axes)
            out.append((f"errors_{part}", fig))
    return out


def plot_errors(runs: list[Run], out_dir: Path, style: FigureStyle = SCREEN) -> list[Path]:
    """Write :func:`error_figures` into ``out_dir``; returns the files."""
    written: list[Path] = []
    for stem, fig in error_figures(runs, style):
        written += save_styled(fig, out_dir / stem, style)
    return written


def _line(ax: Any, r: Run, x: np.ndarray, y: np.ndarray, label: str | None) -> None:
    kin = r.summary["plant"] == "kinematic"
    style = {"color": "k", "lw": 1.0} if kin else {}
    ax.plot(x, y, ":" if kin else "-", label=label, **style)


def run_figures(runs: list[Run], style: FigureStyle = SCREEN) -> list[tuple[str, Any]]:
    """Per scenario: the joints (Fig 4/5 style; a kinematic run dotted black), the x-y
    paths (Fig 6/7) and a governed run's λ(t). Returns (file stem, figure) pairs.
    """
    out: list[tuple[str, Any]] = []
    by_name: dict[str, list[Run]] = {}
    for r in runs:
        by_name.setdefault(r.summary["name"], []).append(r)
    with drawing(style):
        for name, group in by_name.items():
            group.sort(key=lambda r: PLANT_ORDER.index(r.summary["plant"]))
            if "theta1" in group[0].summary["final"]:
                fig, axes, legend_ax = panels_and_legend(
                    style, 3, panel_aspect=0.3, legend_rows=len(group) + 1
                )
                for i, ax in enumerate(axes):
                    for r in group:
                        q = r.arrays["q"]
                        lab = r.plant_label if i == 0 else None
                        _line(ax, r, r.arrays["t"], np.degrees(q[:, Q.THETA1 + i]), lab)
                    tgt = np.degrees(group[0].summary["target"][f"theta{i + 1}"])
                    ax.axhline(tgt, color="tab:red", lw=0.7, label="target" if i == 0 else None)
                    ax.set_ylabel(f"θ{i + 1} [deg]")
                    ax.grid(alpha=0.3)
                axes[0].set_title(f"{name}: joint angles")
                axes[-1].set_xlabel("t [s]")
                legend_in(legend_ax, axes)
                out.append((f"{name}_joints", fig))
            if "x" in group[0].summary["final"]:
                fig, axes, legend_ax = panels_and_legend(
                    style, 1, panel_aspect=0.8, legend_rows=len(group)
                )
                for r in group:
                    q = r.arrays["q"]
                    _line(axes[0], r, q[:, Q.X], q[:, Q.Y], r.plant_label)
                axes[0].set_aspect("equal", adjustable="datalim")
                axes[0].set_xlabel("x [m]")
                axes[0].set_ylabel("y [m]")
                axes[0].grid(alpha=0.3)
                axes[0].set_title(f"{name}: platform paths")
                legend_in(legend_ax, axes)
                out.append((f"{name}_xy", fig))
            governed = [r for r in group if "governor_lambda" in r.arrays]
            if governed:
                fig, axes, legend_ax = panels_and_legend(style, 1, legend_rows=len(governed))
                for r in governed:
                    axes[0].plot(r.arrays["t"], r.arrays["governor_lambda"], label=r.plant_label)
                axes[0].set_yscale("log")
                axes[0].set_xlabel("t [s]")
                axes[0].set_ylabel("λ [-] (the command is λ ζr)")
                axes[0].grid(alpha=0.3, which="both")
                axes[0].set_title(f"{name}: the governor's λ")
                legend_in(legend_ax, axes)
                out.append((f"{name}_lambda", fig))
    return out


def plot(runs: list[Run], out_dir: Path, style: FigureStyle = SCREEN) -> list[Path]:
    """Write :func:`run_figures` into ``out_dir``; returns the files."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for stem, fig in run_figures(runs, style):
        written += save_styled(fig, out_dir / stem, style)
    return written
