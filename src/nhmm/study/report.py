"""A study's report: figures (PNG) and a Markdown summary of its results table.

- ``errors_ecdf.png``: the ECDF of ``rank_by`` per law × plant, log scale, from 0 (a
  run that failed counts as +∞: the curve stops short of 1 by the failure fraction);
- ``vs_<param>.png``: ``rank_by`` against each varied parameter (arrays such as a
  platform start are shown by their norm: the start's distance for a pose);
- ``turns.png``: turn-count histograms per law × plant, when the study ranks a platform
  error (``rank_by = "errors.platform_…"``: a platform law is what is compared);
- ``report.md``: per law × plant the runs, failures, median, 90th percentile and worst
  of ``rank_by`` (completed runs), and for a platform study the turns and the time to
  the settle threshold.

``--style paper`` writes the figures as PDF and SVG one column wide (:mod:`nhmm.plots`).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.plots import (
    drawing,
    figure_style,
    legend_in,
    panels_and_legend,
    save_styled,
)
from nhmm.study import coupling, leaderboard, pairs
from nhmm.study.ecdf import ecdf_figure, ecdf_steps
from nhmm.study.ecdf import groups_of as _groups
from nhmm.study.ecdf import unit_of as _unit
from nhmm.study.ecdf import values_of as _values
from nhmm.study.results import Results, read_plan


def _fmt(v: float | None) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return f"{v:.3g}"


def _param_number(v: Any) -> float:
    """A parameter as one number: itself, or an array's norm of its first two entries."""
    if isinstance(v, str):
        arr = np.asarray(json.loads(v), dtype=float)
        return float(np.hypot(arr[0], arr[1])) if arr.size >= 2 else float(arr[0])
    return float(v)


def _platform_study(rank_by: str) -> bool:
    return rank_by.startswith("errors.platform")


def summary_table(rows: list[dict[str, Any]], rank_by: str) -> list[dict[str, Any]]:
    """Per law × plant: runs, failures, median / p90 / worst of rank_by, turns, settle time."""
    key = f"summary.{rank_by}"
    table = []
    for (law, plant), rs in sorted(_groups(rows).items()):
        v = _values(rs, key)
        entry: dict[str, Any] = {
            "law": law,
            "plant": plant,
            "runs": len(rs),
            "failed": sum(bool(r["failed"]) for r in rs),
            "median": float(np.median(v)) if v.size else None,
            "p90": float(np.percentile(v, 90)) if v.size else None,
            "worst": float(np.max(v)) if v.size else None,
        }
        turns = _values(rs, "summary.turns.total")
        if turns.size and _platform_study(rank_by):
            entry["turns_median"] = float(np.median(turns))
            entry["turns_max"] = float(np.max(turns))
        settle = _values(rs, "summary.settle_time_s.platform_position_m")
        if settle.size and _platform_study(rank_by):
            entry["settle_median_s"] = float(np.median(settle))
            entry["settled"] = int(settle.size)
        table.append(entry)
    return table


def markdown(name: str, rank_by: str, table: list[dict[str, Any]], threshold: Any) -> str:
    """The report's first sections: ``rank_by`` per law × plant, and the platform's turns."""
    lines = [
        f"# Study {name}",
        "",
        f"`{rank_by}` over the completed runs (failed: runs that did not complete).",
        "",
        "| law | plant | runs | failed | median | p90 | worst |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in table:
        lines.append(
            f"| {e['law']} | {e['plant']} | {e['runs']} | {e['failed']} | {_fmt(e['median'])} "
            f"| {_fmt(e['p90'])} | {_fmt(e['worst'])} |"
        )
    if any("turns_median" in e or "settle_median_s" in e for e in table):
        lines += [
            "",
            f"Platform: turns, and time to the settle threshold ({threshold} m) of the runs "
            "that reach it.",
            "",
            "| law | plant | turns median | turns max | settled runs | median time [s] |",
            "|---|---|---|---|---|---|",
        ]
        for e in table:
            lines.append(
                f"| {e['law']} | {e['plant']} | {_fmt(e.get('turns_median'))} "
                f"| {_fmt(e.get('turns_max'))} | {e.get('settled', 0)} "
                f"| {_fmt(e.get('settle_median_s'))} |"
            )
    return "\n".join(lines) + "\n"


def report(out: str | os.PathLike[str], *, style: str = "screen") -> list[Path]:
    """Write the report into ``out/report/``; returns the files written.

    Args:
        out: The study folder.
        style: Figures as ``"screen"`` PNG or ``"paper"`` PDF and SVG
            (:data:`nhmm.plots.STYLES`).
    """
    out = Path(out)
    fig_style = figure_style(style)
    plan = read_plan(out)
    rank_by = plan["rank_by"]
    key = f"summary.{rank_by}"
    rows = Results(out).rows()
    dest = out / "report"
    dest.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    groups = _groups(rows)

    fig = ecdf_figure(groups, key, rank_by, f"{plan['name']}: {len(rows)} runs", fig_style)
    written += save_styled(fig, dest / "errors_ecdf", fig_style)

    with drawing(fig_style):
        for param in plan["vary"]:
            fig, axes, legend_ax = panels_and_legend(
                fig_style, 1, panel_aspect=0.55, legend_rows=len(groups)
            )
            ax = axes[0]
            for (law, plant), rs in sorted(groups.items()):
                ok = [r for r in rs if not r["failed"] and isinstance(r.get(key), int | float)]
                if ok:
                    px = [_param_number(r[f"param.{param}"]) for r in ok]
                    py = [max(float(r[key]), 1e-16) for r in ok]
                    ax.scatter(px, py, s=9, label=f"{law} / {plant}")
            ax.set_yscale("log")
            ax.set_xlabel(f"{param} (arrays: the norm of the first two entries)")
            ax.set_ylabel(f"{rank_by} [{_unit(rank_by)}]")
            ax.grid(True, which="both", alpha=0.3)
            legend_in(legend_ax, axes)
            written += save_styled(fig, dest / f"vs_{param.replace('.', '_')}", fig_style)

        turned = {g: _values(rs, "summary.turns.total") for g, rs in sorted(groups.items())}
        turned = {g: v for g, v in turned.items() if v.size}
        if turned and _platform_study(rank_by):  # one panel per plant: their ranges differ
            import matplotlib.pyplot as plt

            plants = sorted({plant for _, plant in turned})
            w = fig_style.width_in
            fig, axes2 = plt.subplots(
                1, len(plants), figsize=(w, 0.6 * w), squeeze=False, layout="constrained"
            )
            for ax, plant in zip(axes2[0], plants, strict=True):
                mine = {law: v for (law, p), v in turned.items() if p == plant}
                top = int(max(v.max() for v in mine.values()))
                bins = [b - 0.5 for b in range(top + 2)]
                for law, v in mine.items():
                    ax.hist(v, bins=bins, histtype="step", lw=1.5, label=law)
                ax.set_title(plant)
                ax.set_xlabel("turns [-]")
                ax.set_ylabel("runs [-]")
                ax.legend()
            written += save_styled(fig, dest / "turns", fig_style)

    table = summary_table(rows, rank_by)
    threshold = next((r.get("summary.settle_threshold") for r in rows if not r["failed"]), None)
    md = dest / "report.md"
    md.write_text(markdown(plan["name"], rank_by, table, threshold))
    laws = list(dict.fromkeys(r["law"] for r in plan["runs"]))
    ol = leaderboard.open_loop_of(out, laws) or pairs.OPEN_LOOP
    written += pairs.write(rows, rank_by, dest, md, ol)  # laws vs the open loop, per sample
    written += leaderboard.write(out, plan, rows, dest, md, fig_style)
    written += coupling.write(rows, plan, dest, md)
    (dest / "report.json").write_text(json.dumps(table, indent=1) + "\n")
    written += [md, dest / "report.json"]
    return written


__all__ = ["ecdf_figure", "ecdf_steps", "markdown", "report", "summary_table"]
