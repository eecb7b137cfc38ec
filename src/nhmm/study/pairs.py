"""A study's laws against its open loop, pair by pair: each law's window figures and, per
parameter set (the same start and target for every law), its error over the open loop's.

The open loop is the study's ``open_loop`` law, by default the one labelled
:data:`OPEN_LOOP` (a study without one gets the window
figures only). The ratio of a pair is ``window.<key>.max`` of the law over the open
loop's on the same sample and plant: 1/30 means the feedback's worst error over the hold
window is 30× below the open loop's there.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

OPEN_LOOP = "open_loop"
"""The law label a study's feedback laws are compared with."""
FIGURES = ("max", "rms", "median")
"""The window figures reported per law (nhmm.windows.window_stats)."""


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, int | float) and np.isfinite(v) else None


def pair_table(rows: list[dict[str, Any]], key: str, open_loop: str = OPEN_LOOP) -> dict[str, Any]:
    """Per law × plant: median and worst of each window figure of ``key`` over the completed
    runs, and (laws other than the open loop) the ratio of its window max to the open loop's
    per sample: ``ratios`` (sample -> ratio), median, worst and the worst pair's sample.

    Args:
        rows: The study's rows (:class:`nhmm.study.results.Results`).
        key: An error key of summary.json ``window`` (e.g. ``arm_max_joint_rad``).
        open_loop: The law label the ratios divide by (a study's ``open_loop``).
    """
    by: dict[tuple[str, str], dict[int, dict[str, Any]]] = {}
    for r in rows:
        if not r.get("failed"):
            by.setdefault((r["law"], r["plant"]), {})[int(r["sample"])] = r
    out: dict[str, Any] = {}
    for (law, plant), runs in sorted(by.items()):
        entry: dict[str, Any] = {"law": law, "plant": plant, "runs": len(runs)}
        for fig in FIGURES:
            v = [_num(r.get(f"summary.window.{key}.{fig}")) for r in runs.values()]
            vals = np.array([x for x in v if x is not None])
            entry[fig] = {
                "median": float(np.median(vals)) if vals.size else None,
                "worst": float(np.max(vals)) if vals.size else None,
            }
        ref = by.get((open_loop, plant))
        if law != open_loop and ref:
            ratios = {}
            for s, r in runs.items():
                a = _num(r.get(f"summary.window.{key}.max"))
                b = _num(ref[s].get(f"summary.window.{key}.max")) if s in ref else None
                if a is not None and b:
                    ratios[s] = a / b
            if ratios:
                worst = max(ratios, key=lambda s: ratios[s])
                entry["ratio"] = {
                    "median": float(np.median(list(ratios.values()))),
                    "worst": ratios[worst],
                    "worst_sample": worst,
                    "per_sample": {str(s): v for s, v in sorted(ratios.items())},
                }
        out[f"{law}/{plant}"] = entry
    return out


def markdown(table: dict[str, Any], key: str, open_loop: str = OPEN_LOOP) -> str:
    """The table as a report.md section."""
    lines = [
        "",
        f"## Window figures of `{key}` and the ratio to `{open_loop}`",
        "",
        "Median and worst over the runs of the window max, RMS and median; ratio: the law's "
        f"window max over `{open_loop}`'s on the same sample (median, worst, worst sample).",
        "",
        "| law | plant | runs | max med / worst | RMS med / worst | median med / worst "
        "| ratio median | ratio worst (sample) |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def g(v: float | None) -> str:
        return "–" if v is None else f"{v:.3g}"

    for e in table.values():
        figs = " | ".join(f"{g(e[f]['median'])} / {g(e[f]['worst'])}" for f in FIGURES)
        r = e.get("ratio")
        ratio = f"{g(r['median'])} | {g(r['worst'])} ({r['worst_sample']})" if r else "– | –"
        lines.append(f"| {e['law']} | {e['plant']} | {e['runs']} | {figs} | {ratio} |")
    return "\n".join(lines) + "\n"


def write(
    rows: list[dict[str, Any]], rank_by: str, dest: Path, md: Path, open_loop: str = OPEN_LOOP
) -> list[Path]:
    """Append the section to ``md`` and write ``dest/pairs.json`` when ``rank_by`` is a window
    figure (``window.<key>.<figure>``); returns the files written (none otherwise).
    """
    parts = rank_by.split(".")
    if len(parts) != 3 or parts[0] != "window":
        return []
    table = pair_table(rows, parts[1], open_loop)
    with md.open("a") as f:
        f.write(markdown(table, parts[1], open_loop))
    out = dest / "pairs.json"
    out.write_text(json.dumps(table, indent=1) + "\n")
    return [out]
