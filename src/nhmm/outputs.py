"""What a run leaves in its folder besides the recordings: summary.json, arrays.npz, the table.

Files are written atomically (a temporary file renamed over the old one), so
a reader never sees half of one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from nhmm.errors import NhmmError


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


def save_arrays(path: Path, res: Any) -> None:
    """The run's logged arrays (for ``nhmm compare`` and your own analysis), written atomically."""
    import numpy as np

    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(
        tmp,
        t=res.t,
        q=res.q,
        zeta=res.zeta,
        zeta_ref=res.zeta_ref,
        zeta_ref_dot=res.zeta_ref_dot,
        torque=res.torque,
        torque_names=np.array(res.torque_names, dtype=str),
    )
    os.replace(tmp, path)


def _fmt(v: Any) -> str:
    if v is None:
        return "never"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def print_table(summary: dict[str, Any], out_dir: Path) -> None:
    rows: list[tuple[str, str]] = [
        ("scenario", summary["name"]),
        ("plant", summary["plant"]),
        ("status", summary["status"]),
        ("simulated [s]", _fmt(summary["duration_s"])),
        ("steps", _fmt(summary["steps"])),
        ("wall [s]", _fmt(summary["wall_s"])),
    ]
    for k, v in summary["errors"].items():
        rows.append((f"final error {k}", _fmt(v)))
    for part, r in summary.get("reached", {}).items():
        tol = ", ".join(f"{k} <= {v:g}" for k, v in r["tolerance"].items())
        rows.append((f"{part} reached target", f"{'yes' if r['reached'] else 'NO'} ({tol})"))
    for k, v in summary["settle_time_s"].items():
        rows.append((f"t({k} < {summary['settle_threshold']:g}) [s]", _fmt(v)))
    for k, v in summary.get("drift", {}).items():
        rows.append((f"drift vs kinematic {k}", _fmt(v)))
    if "turns" in summary:
        tr = summary["turns"]
        rows.append(("turns x / y / total", f"{tr['x']} / {tr['y']} / {tr['total']}"))
    for k, v in summary["max_abs"].items():
        rows.append((f"max |{k}|", _fmt(v)))
    tau = summary.get("torque", {}).get("max_abs", {})
    if tau:
        rows.append(("max |torque| [N m]", ", ".join(f"{k} {_fmt(v)}" for k, v in tau.items())))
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
