"""What a run leaves in its folder besides the recordings: summary.json, arrays.npz, the table.

Files are written atomically (a temporary file renamed over the old one), so
a reader never sees half of one.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm import __version__
from nhmm.bundled import resolve_scenario
from nhmm.errors import NhmmError, ScenarioError
from nhmm.result import RunResult
from nhmm.scenario import Scenario, load_scenario
from nhmm.state import Q_NAMES, ZETA_NAMES

if TYPE_CHECKING:
    from nhmm.recording.session import RecordOptions


def make_out_dir(out_dir: Path) -> None:
    """Create the output folder, or say why it cannot be (rc 2), before any work is done."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".nhmm-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        what = (
            "exists and is not a folder"
            if out_dir.exists() and not out_dir.is_dir()
            else (err.strerror or str(err))
        )
        raise NhmmError(f"output folder '{out_dir}' (--out): {what}") from None


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON so that ``path`` is always either the old or the new complete file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")
    os.replace(tmp, path)


def save_arrays(path: Path, res: RunResult) -> None:
    """The run's logged arrays (for ``nhmm compare`` and your own analysis), written atomically:
    ``t``, ``q`` (columns named by ``q_names``), ``zeta``, ``zeta_ref``, ``zeta_ref_dot``
    (``zeta_names``), ``torque`` (``torque_names``), ``error_<name>`` per part, and for a
    governed run ``governor_lambda`` and ``governor_clock_s``.
    """
    tmp = path.with_name(path.name + ".tmp.npz")
    arrays: dict[str, np.ndarray] = {
        "t": res.t,
        "q": res.q,
        "zeta": res.zeta,
        "zeta_ref": res.zeta_ref,
        "zeta_ref_dot": res.zeta_ref_dot,
        "torque": res.torque,
        "torque_names": np.array(res.torque_names, dtype=str),
        "q_names": np.array(Q_NAMES, dtype=str),
        "zeta_names": np.array(ZETA_NAMES, dtype=str),
    }
    arrays.update({f"error_{k}": v for k, v in run_errors(res).items()})
    if res.governor is not None:
        arrays["governor_lambda"] = res.governor[:, 0]
        arrays["governor_clock_s"] = res.governor[:, 1]
    np.savez_compressed(tmp, **arrays)  # type: ignore[arg-type]
    os.replace(tmp, path)


def run_errors(res: RunResult) -> dict[str, np.ndarray]:
    """Each part's error to its target at every logged instant (:func:`nhmm.targets.errors`)."""
    from nhmm.controllers import build_platform
    from nhmm.targets import errors

    if not len(res.t):
        return {}
    return errors(res.scenario, build_platform(res.scenario), res.t, res.q)


def _fmt(v: Any) -> str:
    if v is None:
        return "never"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _window_text(w: dict[str, Any] | None) -> str:
    """``; over a–b s: max …, RMS …, median …`` for a window's figures (empty without)."""
    if not w or w.get("max") is None:
        return "" if not w else f"; no sample in {_fmt(w['start_s'])}-{_fmt(w['end_s'])} s"
    return (
        f"; over {_fmt(w['start_s'])}-{_fmt(w['end_s'])} s: max {_fmt(w['max'])}, "
        f"RMS {_fmt(w['rms'])}, median {_fmt(w['median'])}"
    )


def print_table(summary: dict[str, Any], out_dir: Path) -> None:
    """Print a run's summary as the table ``nhmm run`` shows, with where its files went."""
    rows: list[tuple[str, str]] = [
        ("scenario", summary["name"]),
        ("plant", summary["plant"]),
        ("status", summary["status"]),
        ("simulated [s]", _fmt(summary["duration_s"])),
        ("steps", _fmt(summary["steps"])),
        ("wall, stepping [s]", _fmt(summary["wall_s"])),
    ]
    window = summary.get("window", {})
    for k, v in summary["errors"].items():
        rows.append((f"final error {k}", _fmt(v) + _window_text(window.get(k))))
    for part, r in summary.get("reached", {}).items():
        tol = ", ".join(f"{k} <= {v:g}" for k, v in r["tolerance"].items())
        rows.append((f"{part} reached target", f"{'yes' if r['reached'] else 'NO'} ({tol})"))
    for k, v in summary["settle_time_s"].items():
        rows.append((f"t({k} < {summary['settle_threshold']:g}) [s]", _fmt(v)))
    drift = summary.get("drift", {})
    for k, v in drift.items():
        if k != "window":
            extra = _window_text(drift.get("window", {}).get(k))
            rows.append((f"drift vs kinematic {k}", _fmt(v) + extra))
    if "turns" in summary:
        tr = summary["turns"]
        rows.append(("turns x / y / total", f"{tr['x']} / {tr['y']} / {tr['total']}"))
    for k, v in summary["max_abs"].items():
        rows.append((f"max |{k}|", _fmt(v)))
    tau = summary.get("torque", {}).get("max_abs", {})
    if tau:
        rows.append(("max |torque| [N m]", ", ".join(f"{k} {_fmt(v)}" for k, v in tau.items())))
    gov = summary.get("governor")
    if gov:
        rows.append(
            (
                "governor",
                f"{gov['mode']}: λ min {_fmt(gov['lambda_min'])}, law clock "
                f"{_fmt(gov['clock_s'])} s ({_fmt(gov['lag_s'])} s behind)",
            )
        )
    slip = summary.get("slip", {})
    for key, label in (
        ("wheel_friction_use_max", "max wheel friction use (1: slides)"),
        ("gear_friction_use_max", "max gear friction use (1: slides)"),
        ("train_deflection_max_rad", "max gear-train deflection [rad]"),
    ):
        if slip.get(key):
            rows.append((label, _fmt(slip[key])))
    rows.append(("outputs", str(out_dir)))
    width = max(len(r[0]) for r in rows)
    for k, v in rows:
        print(f"  {k.ljust(width)}  {v}")


@dataclass
class FolderRun:
    """A run written to its folder: the summary (as in summary.json), the folder, the result."""

    summary: dict[str, Any]
    out_dir: Path
    result: RunResult

    @property
    def stopped_early(self) -> bool:
        """The run did not reach its duration (an error in the run or Ctrl-C)."""
        return not self.result.completed


def law_name(law: Any) -> str:
    """``module:name`` of a law given in Python (its class's for an instance)."""
    named = law if hasattr(law, "__qualname__") else type(law)
    return f"{getattr(named, '__module__', '?')}:{named.__qualname__}"


def run_to_folder(
    scenario: Scenario | str | Path,
    *,
    plant: str | None = None,
    duration: float | None = None,
    out_dir: str | os.PathLike[str] | None = None,
    record: RecordOptions | None = None,
    overrides: dict[str, Any] | None = None,
    progress: bool | str | None = False,
    laws: dict[str, Any] | None = None,
    isolate: bool = False,
) -> FolderRun:
    """Run a scenario and write its folder: summary.json, arrays.npz, PNG plots, recordings.

    What ``nhmm run`` does, as a library call (``nhmm compare`` and studies use it too).
    On a dynamic plant the kinematic twin is run as well, for ``drift``.

    Args:
        scenario: A validated scenario, a scenario file, or the name of a bundled one.
        plant: Plant name overriding the scenario's.
        duration: Simulated time [s] overriding the scenario's.
        out_dir: The run's folder; default ``recordings/<name>_<plant>``.
        record: Recording options (None: the scenario's ``[record]``).
        overrides: Dotted scenario keys to replace (:meth:`Scenario.with_overrides`).
        progress: As for :func:`nhmm.run.simulate`.
        laws: ``platform_law`` / ``arm_law`` for :func:`nhmm.run.simulate` (a law given in
            Python; summary.json names it under ``laws``).
        isolate: Run the simulations in a child process where :mod:`nhmm.isolation` can
            (not with ``laws``): the plots are drawn after the child's memory is returned
            (``nhmm run`` does; the result is the same).

    Raises:
        ScenarioError: Bad input (a key, a value, a step the plant cannot take), naming
            the file.
    """
    from nhmm.isolation import in_child
    from nhmm.metrics import drift, finite_or_none, summarize
    from nhmm.plots import plot_run

    if isinstance(scenario, Scenario):
        sc, path = scenario, None
    else:
        path = resolve_scenario(str(scenario))
        sc = load_scenario(path)
    where = str(path) if path is not None else f"scenario '{sc.name}'"
    if overrides:
        sc = sc.with_overrides(overrides, source=f"{where} with --set")
    plant = sc.plant if plant is None else plant
    out = Path(out_dir) if out_dir is not None else Path("recordings") / f"{sc.name}_{plant}"
    make_out_dir(out)

    def both() -> tuple[RunResult, RunResult | str | None]:
        return _run_and_twin(sc, plant, duration, out, record, progress, laws or {}, path)

    res, kin = in_child(both) if isolate and not laws else both()
    summary = summarize(res)
    if isinstance(kin, str):
        summary["drift_skipped"] = kin
    elif kin is not None:
        starts = {k: w["start_s"] for k, w in summary["window"].items()}
        # a twin that turned non-finite has non-finite drift: JSON's null, not inf
        summary["drift"] = finite_or_none(drift(res, kin, starts))
    save_arrays(out / "arrays.npz", res)
    if path is not None:
        summary["scenario_file"] = str(path)
    if overrides:
        summary["overrides"] = overrides
    if laws:
        summary["laws"] = {k: law_name(v) for k, v in laws.items() if v is not None}
    summary["nhmm_version"] = __version__
    write_json_atomic(out / "summary.json", summary)
    plots = plot_run(res, out)
    summary["plots"] = [p.name for p in plots]
    write_json_atomic(out / "summary.json", summary)
    return FolderRun(summary, out, res)


def _run_and_twin(
    sc: Scenario,
    plant: str,
    duration: float | None,
    out: Path,
    record: RecordOptions | None,
    progress: bool | str | None,
    laws: dict[str, Any],
    path: Path | None,
) -> tuple[RunResult, RunResult | str | None]:
    """The run (recorded into ``out``) and, on a dynamic plant, its kinematic twin (None on
    the kinematic plant; why not, when the twin cannot run): :func:`run_to_folder`'s
    simulations, the part that loads numba, MuJoCo and Rerun.
    """
    from nhmm import compiled
    from nhmm.lean_numba import install
    from nhmm.run import simulate

    if compiled.wanted():
        install()  # cached kernels load without numba's compiler registries
    try:
        res = simulate(
            sc,
            plant=plant,
            duration=duration,
            record_dir=out,
            record=record,
            progress=progress,
            **laws,
        )
    except ScenarioError as err:  # checks that need the plant: name the file too
        raise ScenarioError(f"{path}: {err}" if path is not None else str(err)) from None
    if res.plant == "kinematic":
        return res, None
    try:
        kin = simulate(sc, plant="kinematic", duration=duration, progress=False, **laws)
    except ScenarioError as err:  # e.g. a step the continuous law cannot be resolved with
        return res, f"no kinematic twin: {err}"
    return res, kin
