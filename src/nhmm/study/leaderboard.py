"""A study's leaderboard per plant: how each law did on the plant, over the study's runs.

One row per law, from the results table only (``summary.<key>`` columns, so a report of a
study under way works on the rows it has, and says "n of N runs"):

- reached: the fraction of the finished runs whose part reached its target (the
  summary's ``reached.<part>.reached``: every error of the part within its tolerance);
- time to 1e-3: the settle time (first instant from which the error stays below the
  summary's ``settle_threshold`` to the end), median and worst over the runs, a run that
  never settles counted as +∞ (shown "never");
- final error (at the end of the run) and window error (the max over the summary's hold
  window, e.g. the study's ``window.start_s`` … end), median and worst;
- turns (the platform's), path length (the row's ``path.platform_xy_m``, arc length of
  (x, y) [m], or ``path.arm_joint_rad``, arc length of (θ1, θ2, θ3) [rad]: the part's;
  :func:`nhmm.study.jobs.path_lengths`), max torque (the largest ``torque.max_abs``),
  friction-cone use (the largest of the wheels' and gears' ``slip.*_friction_use_max``:
  1 is the cone's edge), the governor's slowdown;
- the ratio to the open loop: the law's window max over the open loop's on the same
  sample and plant (median, worst).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.study.jobs import PATH_COLUMNS
from nhmm.study.pairs import OPEN_LOOP

PART_KEYS = {"platform": "platform_position_m", "arm": "arm_max_joint_rad"}
"""The error key a part's leaderboard ranks (summary ``errors`` / ``window``)."""
UNITS = {"platform": "m", "arm": "rad"}
PATH_HEADS = {"platform": "path (x, y) [m]", "arm": "path (θ1, θ2, θ3) [rad]"}
"""The path column's header per part (its length: :data:`nhmm.study.jobs.PATH_COLUMNS`)."""
PATH_TEXT = {
    "platform": "the arc length of the platform's (x, y) in the plane",
    "arm": "the arc length of the arm's joints (θ1, θ2, θ3) in joint space (Euclidean)",
}
ROUND_OFF = 1e-12
"""Errors [m, rad] at or below which two runs are both at double round-off (coordinates of
order 1 carry ~1e-16 each, grown ~1e3-fold over 1e4-1e6 steps): their ratio says nothing
and is left out."""


def part_of(rank_by: str) -> str:
    """The part a study compares: ``arm`` if its ``rank_by`` names the arm, else ``platform``."""
    return "arm" if "arm_" in rank_by else "platform"


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def _stats(vals: list[float | None], never_inf: bool = False) -> dict[str, Any]:
    """Median and worst (max) of the values; None entries dropped, or +∞ (``never_inf``)."""
    if never_inf:
        v = np.array([math.inf if x is None else x for x in vals], dtype=float)
    else:
        v = np.array([x for x in vals if x is not None and math.isfinite(x)], dtype=float)
    if not v.size:
        return {"median": None, "worst": None, "n": 0}
    return {"median": float(np.median(v)), "worst": float(np.max(v)), "n": int(v.size)}


def _largest(row: dict[str, Any], prefix: str, suffix: str = "") -> float | None:
    """The largest numeric column of ``row`` named ``prefix…suffix`` (None: none)."""
    found = [_num(v) for k, v in row.items() if k.startswith(prefix) and k.endswith(suffix)]
    vals = [v for v in found if v is not None]
    return max(vals) if vals else None


def _span(rows: list[dict[str, Any]], key: str) -> str:
    """The hold window of the rows, "start–end" [s] (ranges where the runs differ)."""

    def rng(col: str) -> str:
        v = [_num(r.get(f"summary.window.{key}.{col}")) for r in rows]
        f = sorted({round(x, 1) for x in v if x is not None})
        return "?" if not f else f"{f[0]:g}" if len(f) == 1 else f"{f[0]:g}…{f[-1]:g}"

    return f"{rng('start_s')}–{rng('end_s')}" if rows else "—"


def open_loop_ratios(
    rows: list[dict[str, Any]], law: str, plant: str, open_loop: str | None, key: str
) -> dict[int, float]:
    """Per sample: the law's ``window.<key>.max`` over the open loop's, same sample and plant."""
    if open_loop is None or law == open_loop:
        return {}
    col = f"summary.window.{key}.max"
    ref = {
        int(r["sample"]): _num(r.get(col))
        for r in rows
        if r["law"] == open_loop and r["plant"] == plant and not r["failed"]
    }
    out = {}
    for r in rows:
        if r["law"] != law or r["plant"] != plant or r["failed"]:
            continue
        a, b = _num(r.get(col)), ref.get(int(r["sample"]))
        if a is not None and b and max(a, b) > ROUND_OFF:
            out[int(r["sample"])] = a / b
    return out


def leaderboard(
    rows: list[dict[str, Any]],
    planned: dict[tuple[str, str], int],
    part: str,
    open_loop: str | None = None,
) -> dict[str, list[dict[str, Any]]]:
    """Per plant, one entry per law (in ``planned``'s order) over its finished rows.

    Args:
        rows: The study's rows (:class:`nhmm.study.results.Results`).
        planned: (law, plant) -> runs planned, in the study's law order.
        part: ``"platform"`` or ``"arm"`` (:data:`PART_KEYS`).
        open_loop: The law the ratios divide by (None: no ratios).

    Returns:
        plant -> entries (dicts of the figures in the module's docstring).
    """
    key = PART_KEYS[part]
    out: dict[str, list[dict[str, Any]]] = {}
    for (law, plant), n_planned in planned.items():
        rs = [r for r in rows if r["law"] == law and r["plant"] == plant]
        ok = [r for r in rs if not r["failed"]]
        reached = [bool(r.get(f"summary.reached.{part}.reached")) for r in ok]
        ratios = open_loop_ratios(rows, law, plant, open_loop, key)
        entry = {
            "law": law,
            "plant": plant,
            "planned": n_planned,
            "finished": len(rs),
            "failed": len(rs) - len(ok),
            "reached": (sum(reached) / len(ok)) if ok else None,
            "settle_s": _stats([_num(r.get(f"summary.settle_time_s.{key}")) for r in ok], True),
            "final": _stats([_num(r.get(f"summary.errors.{key}")) for r in ok]),
            "window": _stats([_num(r.get(f"summary.window.{key}.max")) for r in ok]),
            "window_span": _span(ok, key),
            "turns": _stats(  # the platform's (an arm study's platform follows its circle)
                [_num(r.get("summary.turns.total")) for r in ok if part == "platform"]
            ),
            "path": _stats([_num(r.get(PATH_COLUMNS[part])) for r in ok]),
            "torque_nm": _stats([_largest(r, "summary.torque.max_abs.") for r in ok]),
            "friction_use": _stats([_largest(r, "summary.slip.", "_friction_use_max") for r in ok]),
            "slowdown": _stats([_num(r.get("summary.governor.slowdown")) for r in ok]),
            "ratio": _stats(list(ratios.values())),
            "wall_s": _stats([_num(r.get("wall_s")) for r in rs]),
        }
        out.setdefault(plant, []).append(entry)
    return out


def _json_safe(data: Any) -> Any:
    """``data`` with +∞ (a time never reached) as the string ``"never"`` (JSON has no inf)."""
    if isinstance(data, float) and math.isinf(data):
        return "never"
    if isinstance(data, dict):
        return {k: _json_safe(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_json_safe(v) for v in data]
    return data


def _g(v: float | None) -> str:
    if v is None:
        return "—"
    if math.isinf(v):
        return "never"
    return f"{v:.3g}"


def _mw(s: dict[str, Any]) -> str:
    """'median / worst' of a :func:`_stats` dict."""
    if s["median"] is None:
        return "—"
    return f"{_g(s['median'])} / {_g(s['worst'])}"


def markdown(board: dict[str, list[dict[str, Any]]], part: str, open_loop: str | None) -> str:
    """The leaderboards as Markdown: one table per plant, then what each column is."""
    unit = UNITS[part]
    lines: list[str] = []
    for plant, entries in board.items():
        done = sum(e["finished"] for e in entries)
        total = sum(e["planned"] for e in entries)
        lines += [
            "",
            f"### {plant} ({done} of {total} runs)",
            "",
            f"| law | runs | reached | time to 1e-3 [s] | final [{unit}] | window [s] "
            f"| window max [{unit}] | turns | {PATH_HEADS[part]} | max torque [N m] | friction use "
            f"| slowdown | / {open_loop or 'open loop'} |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for e in entries:
            runs = f"{e['finished']} of {e['planned']}" + (
                f" ({e['failed']} failed)" if e["failed"] else ""
            )
            reached = "—" if e["reached"] is None else f"{e['reached']:.0%}"
            head = [_mw(e["settle_s"]), _mw(e["final"]), e["window_span"], _mw(e["window"])]
            cells = [e[k] for k in ("turns", "path", "torque_nm", "friction_use")]
            tail = [_mw(c) for c in [*cells, e["slowdown"], e["ratio"]]]
            lines.append(f"| {e['law']} | {runs} | {reached} | " + " | ".join(head + tail) + " |")
    lines += [
        "",
        "Each cell: median / worst over the law's finished runs on the plant (worst: the "
        "largest; a time to 1e-3 counts a run that never settles as never). Final: the "
        "error at the run's end; window max: the largest error over the hold window "
        "(window: its span in plant time, from the study's `window.start_s` (or the plan's "
        "end + `hold_after_plan_s`) to the run's "
        "end); friction use: the largest share of the friction cone a wheel or gear contact "
        "used (1: slides); slowdown: the governor's (plant time over law time; — "
        f"ungoverned); / {open_loop or 'open loop'}: the law's window max over the open "
        "loop's on the same sample (left out where both are at round-off, <= 1e-12). "
        f"{PATH_HEADS[part].capitalize()}: the length of the logged path, "
        f"{PATH_TEXT[part]}; — for rows made before rows carried it.",
    ]
    return "\n".join(lines) + "\n"


def open_loop_of(out: Path, laws: list[str]) -> str | None:
    """The study's ``open_loop`` (from the folder's study.toml), else the law ``open_loop``."""
    import tomllib

    given = tomllib.loads((out / "study.toml").read_text()).get("open_loop")
    label = given if isinstance(given, str) else OPEN_LOOP
    return label if label in laws else None


def write(
    out: Path,
    plan: dict[str, Any],
    rows: list[dict[str, Any]],
    dest: Path,
    md: Path,
    style: Any,
) -> list[Path]:
    """Append the leaderboards (:mod:`nhmm.study.leaderboard`) to ``md``; write
    ``leaderboard.json``, per plant the ECDFs of the time to 1e-3 and of the window error,
    and the median start's paths (those saved); returns the files written.
    """
    from nhmm.plots import save_styled
    from nhmm.study.ecdf import ecdf_figure, groups_of
    from nhmm.study.paths import paths_figure

    planned: dict[tuple[str, str], int] = {}
    for r in plan["runs"]:
        planned[(r["law"], r["plant"])] = planned.get((r["law"], r["plant"]), 0) + 1
    laws = list(dict.fromkeys(law for law, _ in planned))
    part = part_of(plan["rank_by"])
    ol = open_loop_of(out, laws)
    board = leaderboard(rows, planned, part, ol)
    with md.open("a") as f:
        f.write(f"\n## Leaderboard per plant ({part})\n" + markdown(board, part, ol))
    written = [dest / "leaderboard.json"]
    written[0].write_text(json.dumps(_json_safe(board), indent=1) + "\n")
    key = PART_KEYS[part]
    for plant in board:
        mine = {g: rs for g, rs in groups_of(rows).items() if g[1] == plant}
        n = sum(len(v) for v in mine.values())
        if not n:  # nothing finished on this plant yet: no figure
            continue
        of_plant = sum(v for (_, p), v in planned.items() if p == plant)
        for col, what, stem, unit in (
            (f"summary.settle_time_s.{key}", "time to 1e-3", "time_ecdf", "s"),
            (f"summary.window.{key}.max", "window max", "window_ecdf", UNITS[part]),
        ):
            title = f"{plan['name']} on {plant}: {what} ({n} of {of_plant} runs)"
            label = col.removeprefix("summary.")
            fig = ecdf_figure(mine, col, label, title, style, unit)
            written += save_styled(fig, dest / f"{stem}_{plant}", style)
    fig = paths_figure(out, part, style)
    if fig is not None:
        written += save_styled(fig, dest / "paths_median", style)
    return written


__all__ = [
    "PART_KEYS",
    "leaderboard",
    "markdown",
    "open_loop_of",
    "open_loop_ratios",
    "part_of",
    "write",
]
