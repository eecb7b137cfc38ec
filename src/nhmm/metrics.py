"""Figures of a run: final state, errors, turns, peaks, settling times -> summary.json."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nhmm.controllers import build_platform
from nhmm.geometry import wrap_angle
from nhmm.result import RunResult
from nhmm.state import ZETA_NAMES, Q, Z
from nhmm.targets import errors as target_errors
from nhmm.targets import platform_target

SETTLE_THRESHOLD = 1e-3
"""Errors "settle" when they first stay below this value to the end of the run."""

TURN_SPEED_TOL = 1e-6
"""Samples with |ẋ| (or |ẏ|) at or below this [m/s] carry no sign; a turn needs motion."""

TURN_MERGE_S = 0.05
"""Sign changes of ẋ and of ẏ closer in time than this [s] are one turn (one instant)."""


def sign_changes(t: np.ndarray, rate: np.ndarray, tol: float = TURN_SPEED_TOL) -> np.ndarray:
    """Times at which ``rate`` changes sign, ignoring samples with |rate| <= tol."""
    moving = np.abs(rate) > tol
    tt, s = t[moving], np.sign(rate[moving])
    flips = np.nonzero(s[1:] != s[:-1])[0]
    return tt[flips + 1]


def count_turns(
    t: np.ndarray,
    xdot: np.ndarray,
    ydot: np.ndarray,
    *,
    tol: float = TURN_SPEED_TOL,
    merge_s: float = TURN_MERGE_S,
) -> dict[str, int]:
    """The paper's smoothness measure: sign changes of ẋ, of ẏ, and distinct turning instants."""
    tx = sign_changes(t, xdot, tol)
    ty = sign_changes(t, ydot, tol)
    allt = np.sort(np.concatenate([tx, ty]))
    total = 0
    last = -math.inf
    for ti in allt:
        if ti - last > merge_s:
            total += 1
        last = ti
    return {"x": len(tx), "y": len(ty), "total": total}


def settle_time(
    t: np.ndarray, err: np.ndarray, threshold: float = SETTLE_THRESHOLD
) -> float | None:
    """First time from which ``err`` stays below ``threshold`` to the end; None if never."""
    above = np.nonzero(~(err < threshold))[0]
    if len(above) == 0:
        return float(t[0])
    last = above[-1]
    return None if last == len(t) - 1 else float(t[last + 1])


REACH_TOLERANCE = {
    "platform_position_m": 1e-3,
    "platform_heading_rad": 1e-3,
    "arm_max_joint_rad": 1e-3,
}
"""A part has reached its target when each of its final errors is at most this."""


def reached(errors: dict[str, float]) -> dict[str, dict[str, Any]]:
    """Per part: whether its final errors are within :data:`REACH_TOLERANCE`, and the tolerances.

    A non-finite error never counts as reached."""
    out: dict[str, dict[str, Any]] = {}
    for part in ("platform", "arm"):
        keys = [k for k in errors if k.startswith(part)]
        if keys:
            out[part] = {
                "reached": all(errors[k] <= REACH_TOLERANCE[k] for k in keys),
                "tolerance": {k: REACH_TOLERANCE[k] for k in keys},
            }
    return out


def finite_or_none(data: Any) -> Any:
    """``data`` with every non-finite float replaced by None (JSON has no NaN or inf)."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: finite_or_none(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [finite_or_none(v) for v in data]
    return data


def summarize(res: RunResult) -> dict[str, Any]:
    """The run's summary (the keys of summary.json)."""
    sc = res.scenario
    q, t, zeta = res.q, res.t, res.zeta
    out: dict[str, Any] = {
        "name": sc.name,
        "plant": res.plant,
        "status": res.status,
        "duration_s": round(res.duration_s, 9),
        "dt_s": res.dt,
        "steps": res.steps,
        "wall_s": res.wall_s,
    }
    final: dict[str, float] = {}
    target: dict[str, float] = {}
    errors: dict[str, float] = {}
    settle: dict[str, float | None] = {}
    platform = build_platform(sc)
    err = target_errors(sc, platform, t, q)
    for key in ("platform_position_m", "platform_heading_rad", "arm_max_joint_rad"):
        if key in err:
            errors[key] = float(err[key][-1])
            settle[key] = settle_time(t, err[key])
    if sc.platform is not None:
        tgt = platform_target(sc, platform, float(t[-1]))
        for key, idx in (("x", Q.X), ("y", Q.Y), ("theta", Q.THETA)):
            final[key] = float(q[-1, idx])
        target.update(x=float(tgt[0]), y=float(tgt[1]), theta=float(tgt[2]))
        xdot = zeta[:, Z.V] * np.cos(q[:, Q.THETA])
        ydot = zeta[:, Z.V] * np.sin(q[:, Q.THETA])
        out["turns"] = count_turns(t, xdot, ydot)
    if sc.arm is not None:
        tgt_arm = np.array([*sc.arm.target_rad])
        for i, key in enumerate(("theta1", "theta2", "theta3")):
            final[key] = float(q[-1, Q.THETA1 + i])
            target[key] = float(tgt_arm[i])
        final["phi"] = float(q[-1, Q.PHI])
        target["phi"] = float(sc.arm.phi_target)
    out["final"] = final
    out["target"] = target
    out["errors"] = errors
    out["reached"] = reached(errors)
    missed = [p for p, r in out["reached"].items() if not r["reached"]]
    if res.status == "ok" and missed:
        out["status"] = "target not reached: " + "; ".join(
            f"{k} = {errors[k]:.3g} > {REACH_TOLERANCE[k]:g}"
            for p in missed
            for k in out["reached"][p]["tolerance"]
            if not errors[k] <= REACH_TOLERANCE[k]
        )
    out["settle_time_s"] = settle
    out["settle_threshold"] = SETTLE_THRESHOLD
    out["max_abs"] = {n: float(np.max(np.abs(zeta[:, i]))) for i, n in enumerate(ZETA_NAMES)}
    out["turn_rules"] = {"speed_tol_mps": TURN_SPEED_TOL, "merge_s": TURN_MERGE_S}
    if res.torque_names:
        tau = res.torque
        out["torque"] = {
            "max_abs": {
                n: float(np.max(np.abs(tau[:, i]))) for i, n in enumerate(res.torque_names)
            },
            "rms": {
                n: float(np.sqrt(np.mean(tau[:, i] ** 2))) for i, n in enumerate(res.torque_names)
            },
        }
    out.update(res.extra)
    return finite_or_none(out)


def drift(res: RunResult, kin: RunResult) -> dict[str, float]:
    """Final configuration minus the kinematic plant's, per coordinate of the parts present."""
    sc = res.scenario
    out: dict[str, float] = {}
    a, b = res.q[-1], kin.q[-1]
    if sc.platform is not None:
        out["x"] = float(a[Q.X] - b[Q.X])
        out["y"] = float(a[Q.Y] - b[Q.Y])
        out["theta"] = wrap_angle(float(a[Q.THETA] - b[Q.THETA]))
        out["position_m"] = float(np.hypot(out["x"], out["y"]))
    if sc.arm is not None:
        for i, k in enumerate(("theta1", "theta2", "theta3")):
            out[k] = float(a[Q.THETA1 + i] - b[Q.THETA1 + i])
        out["phi"] = float(a[Q.PHI] - b[Q.PHI])
        out["arm_max_joint_rad"] = float(
            np.max(np.abs(a[Q.THETA1 : Q.THETA3 + 1] - b[Q.THETA1 : Q.THETA3 + 1]))
        )
    return out
