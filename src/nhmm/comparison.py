"""``nhmm compare``: runs side by side — table, Fig 4/5-style plots, errors on a log scale.

:func:`compare` is the library call (``nhmm.compare``); the CLI uses it.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.comparison_plots import PLANT_ORDER, plot, plot_errors
from nhmm.errors import NhmmError
from nhmm.outputs import write_json_atomic
from nhmm.result import RunResult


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
        """The plant's name, with the run's tag where two runs share a plant."""
        return f"{self.summary['plant']}, {self.tag}" if self.tag else self.summary["plant"]

    @property
    def label(self) -> str:
        """The run's label in tables and plots: scenario (plant, tag)."""
        return f"{self.summary['name']} ({self.plant_label})"


def tag_duplicates(runs: list[Run]) -> None:
    """Runs of the same scenario on the same plant (e.g. other settings) get their folder
    name as a tag, so that the table and the legends tell them apart.
    """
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


def runs_of_items(
    items: Sequence[str], *, plants: Sequence[str] | None = None, duration: float | None = None
) -> tuple[list[Path], list[str]]:
    """``nhmm compare``'s arguments as run folders: a folder as it is; a scenario (a file
    or a bundled name) run on ``plants`` (default all three) into recordings/<name>_<plant>
    first. Returns the folders and the scenarios' names.

    Raises:
        NhmmError: A path that is no folder (not called a scenario), or a name that is
            neither a folder nor a scenario (the bundled scenarios are listed).
    """
    from nhmm.bundled import resolve_scenario
    from nhmm.errors import ScenarioError
    from nhmm.outputs import run_to_folder
    from nhmm.recording.session import RecordOptions

    folders: list[Path] = []
    names = []
    for item in items:
        p = Path(item)
        if p.is_dir():
            folders.append(p)
            continue
        if p.suffix != ".toml" and (len(p.parts) > 1 or item.endswith(os.sep)):
            raise NhmmError(
                f"{item}: no such run folder (a run folder holds summary.json and arrays.npz; "
                "give run folders or scenarios, e.g. nhmm compare paper_7_1_arm_ncs)"
            )
        try:
            scen = resolve_scenario(item)
        except ScenarioError as err:
            raise ScenarioError(f"{item}: not a run folder, and {err}") from None
        names.append(scen.stem)
        for plant in plants or PLANT_ORDER:
            out = Path("recordings") / f"{scen.stem}_{plant}"
            print(f"nhmm compare: running {scen.stem} on {plant} -> {out}", file=sys.stderr)
            run_to_folder(
                scen,
                plant=plant,
                duration=duration,
                out_dir=out,
                record=RecordOptions(mcap=False, rrd=False),
                progress=False,
            )
            folders.append(out)
    return folders, names


def compare(
    items: Sequence[RunResult | str | os.PathLike[str]],
    out_dir: str | os.PathLike[str] | None = None,
    *,
    style: str = "screen",
) -> Comparison:
    """Compare runs: run folders (``nhmm run`` outputs) or :class:`RunResult` objects.

    Args:
        items: The runs.
        out_dir: Where to write ``compare.json`` and the plots (joints, paths, errors on a
            log scale over time); None writes nothing.
        style: ``"screen"`` (PNG) or ``"paper"`` (PDF and SVG, 3.5 in wide, fonts
            embedded): :data:`nhmm.plots.STYLES`.
    """
    from nhmm.plots import figure_style

    fig_style = figure_style(style)
    runs = [run_of(i) if isinstance(i, RunResult) else load_run(Path(i)) for i in items]
    tag_duplicates(runs)
    rows = table(runs)
    plots: list[Path] = []
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        plots = plot(runs, out_dir, fig_style) + plot_errors(runs, out_dir, fig_style)
        listed = [str(r.path) for r in runs]
        write_json_atomic(out_dir / "compare.json", {"runs": listed, "table": rows})
    return Comparison(rows, format_table(rows), plots)


def load_run(path: Path) -> Run:
    """The run in folder ``path`` (its summary.json and arrays.npz; else an error)."""
    s, a = path / "summary.json", path / "arrays.npz"
    if not (s.is_file() and a.is_file()):
        raise NhmmError(f"{path}: not a run folder (needs summary.json and arrays.npz)")
    with np.load(a) as z:
        arrays = {k: z[k] for k in z.files}
    return Run(path, json.loads(s.read_text()), arrays)


def table(runs: list[Run]) -> list[dict[str, Any]]:
    """One row per run for ``nhmm compare``'s table: status, final errors, drift, torque, slip."""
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
                "status": s["status"],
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


TABLE_WIDTH = 100
"""Columns of the terminal table at most; the rest of the columns are in compare.json."""

TERMINAL_COLUMNS = {
    "run": "run",
    "status": "status",
    "final_arm_max_joint_rad": "arm err [rad]",
    "final_platform_position_m": "pos err [m]",
    "drift_arm_max_joint_rad": "arm drift [rad]",
    "drift_platform_position_m": "pos drift [m]",
    "path_deviation_m": "path dev [m]",
    "turns": "turns",
    "lambda_min": "λ min",
    "max_abs_torque_Nm": "|τ| max [N m]",
    "max_gear_slip_mps": "gear slip [m/s]",
    "max_wheel_lateral_slip_mps": "wheel slip [m/s]",
    "max_wheel_friction_use": "wheel μ use",
    "max_gear_friction_use": "gear μ use",
    "max_train_deflection_rad": "train defl [rad]",
}
"""Terminal headers of the table's columns, in order of importance: columns are dropped
from the end until the table fits :data:`TABLE_WIDTH`."""


def short_status(status: str) -> str:
    """A status in a few characters for the terminal (compare.json has it whole)."""
    if status.startswith("target not reached"):
        return "missed"
    return status if len(status) <= 12 else status.split(" at ")[0][:12]


def format_table(rows: list[dict[str, Any]], width: int = TABLE_WIDTH) -> str:
    """The table as text of at most ``width`` columns: the columns of
    :data:`TERMINAL_COLUMNS` that hold a value, from the first, while they fit; a last
    line names how many columns were left for compare.json.
    """
    if not rows:
        return ""

    def fmt(c: str, v: Any) -> str:
        if v is None:
            return "-"
        if c == "status":
            return short_status(v)
        return f"{v:.3g}" if isinstance(v, float) else str(v)

    cells = [{c: fmt(c, r[c]) for c in TERMINAL_COLUMNS} for r in rows]
    run_w = min(max(len(c["run"]) for c in cells), width // 3)
    for cell in cells:  # a long run label: its end (the plant) is what tells rows apart
        run = cell["run"]
        cell["run"] = run if len(run) <= run_w else "…" + run[-(run_w - 1) :]
    cols: list[str] = []
    used = -2
    left = 0
    for c, head in TERMINAL_COLUMNS.items():
        if all(r[c] is None for r in rows):
            continue
        w = max(len(head), *(len(cell[c]) for cell in cells))
        if used + 2 + w > width:
            left += 1
            continue
        cols.append(c)
        used += 2 + w
    widths = {c: max(len(TERMINAL_COLUMNS[c]), *(len(cell[c]) for cell in cells)) for c in cols}
    lines = ["  ".join(TERMINAL_COLUMNS[c].ljust(widths[c]) for c in cols).rstrip()]
    lines += ["  ".join(cell[c].ljust(widths[c]) for c in cols).rstrip() for cell in cells]
    if left:
        lines.append(f"({left} more columns in compare.json)")
    return "\n".join(lines)
