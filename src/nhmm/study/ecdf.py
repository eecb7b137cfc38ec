"""ECDF figures of a study's results: the empirical CDF of one summary column per group
(law × plant), failed runs counted in N (the curve stops short of 1 by their fraction).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nhmm.plots import SCREEN, FigureStyle, drawing, legend_in, panels_and_legend


def groups_of(rows: list[dict[str, Any]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """The rows per (law, plant)."""
    out: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        out.setdefault((r["law"], r["plant"]), []).append(r)
    return out


def values_of(rows: list[dict[str, Any]], key: str) -> np.ndarray:
    """The numeric values of column ``key`` over the completed rows, shape (n,)."""
    vals = [r.get(key) for r in rows if not r["failed"]]
    return np.array([float(v) for v in vals if isinstance(v, int | float)], dtype=float)


def ecdf_steps(values: np.ndarray, n_runs: int, lo: float, hi: float) -> tuple[Any, Any]:
    r"""The empirical CDF :math:`F(x) = \#\{v_i \le x\} / N` of ``values`` as a step
    curve from ``lo`` to ``hi`` (``where="post"``): 0 up to the smallest value, a step of
    1/N at each value, ``len(values) / N`` from the largest on; N = ``n_runs`` counts the
    failed runs too (no value: the curve stops short of 1 by their fraction). One run is a
    curve too (0, then one step).

    Returns:
        x and y, shape (len(values) + 2,) each.
    """
    v = np.sort(values)
    x = np.concatenate([[lo], v, [hi]])
    y = np.concatenate([[0.0], np.arange(1, v.size + 1) / n_runs, [v.size / n_runs]])
    return x, y


def ecdf_figure(
    groups: dict[tuple[str, str], list[dict[str, Any]]],
    key: str,
    rank_by: str,
    title: str,
    style: FigureStyle = SCREEN,
    unit: str | None = None,
) -> Any:
    """The ECDF of ``key`` per law × plant on a log x axis (:func:`ecdf_steps`); the x label
    is ``rank_by`` with ``unit`` (default: from its suffix, :func:`unit_of`).
    """
    with drawing(style):
        fig, axes, legend_ax = panels_and_legend(
            style, 1, panel_aspect=0.55, legend_rows=len(groups)
        )
        ax = axes[0]
        values = {g: np.maximum(values_of(rs, key), 1e-16) for g, rs in sorted(groups.items())}
        drawn = [v for v in values.values() if v.size]
        if drawn:
            lo = min(float(v.min()) for v in drawn) / 2
            hi = max(float(v.max()) for v in drawn) * 2
            for (law, plant), v in values.items():
                if v.size:
                    x, y = ecdf_steps(v, len(groups[(law, plant)]), lo, hi)
                    ax.step(x, y, where="post", label=f"{law} / {plant} ({v.size} runs)")
        ax.set_xscale("log")
        ax.set_xlabel(f"{rank_by} [{unit or unit_of(rank_by)}]")
        ax.set_ylabel("fraction of runs ≤ x [-]")
        ax.set_ylim(0, 1.02)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(title)
        legend_in(legend_ax, axes)
    return fig


def unit_of(key: str) -> str:
    """The unit of a summary key by its suffix (``_m``, ``_rad``, ``_s``)."""
    for suffix, unit in (("_m", "m"), ("_rad", "rad"), ("_s", "s"), ("_mps", "m/s")):
        if key.endswith(suffix):
            return unit
    return "-"


__all__ = ["ecdf_figure", "ecdf_steps", "groups_of", "unit_of", "values_of"]
