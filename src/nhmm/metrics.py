"""Figures of a run: final state, errors, turns, peaks, settling times -> summary.json."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nhmm.control.governor import GovernedController
from nhmm.controllers import build_platform
from nhmm.geometry import wrap_angle
from nhmm.reach import REACH_TOLERANCE, reached  # noqa: F401 (re-exported)
from nhmm.result import RunResult
from nhmm.scenario import Scenario
from nhmm.state import ZETA_NAMES, Q
from nhmm.targets import errors as target_errors
from nhmm.targets import platform_target
from nhmm.windows import drift_series, window_starts, window_stats

SETTLE_THRESHOLD = 1e-3
"""Errors "settle" when they first stay below this value to the end of the run."""

TURN_PATH_TOL = 1e-5
"""A turn is a reversal of x (or y) by more than this [m] each way. The mujoco plant's
contacts let the platform creep by up to 2e-7 m (measured: reversals of x and y while
Zhang-Hirschorn turns in place on ``paper_7_2_platform_zhang_hirschorn``), which is not
a turn of the path; 1e-5 is 50× that and 100× below the reach tolerance (1e-3 m)."""

TURN_MERGE_S = 0.05
"""Reversals of x and of y closer in time than this [s] are one turn (one instant)."""


def reversals(t: np.ndarray, x: np.ndarray, tol: float = TURN_PATH_TOL) -> np.ndarray:
    """Times of the extrema at which ``x`` reverses by more than ``tol`` each way (a
    zig-zag filter: a move of less than ``tol`` against the current direction is not one).
    """
    out: list[float] = []
    vals = x.tolist()
    times = t.tolist()
    direction = 0
    hi = lo = vals[0]
    t_hi = t_lo = times[0]
    for ti, xi in zip(times, vals, strict=True):
        if xi > hi:
            hi, t_hi = xi, ti
        if xi < lo:
            lo, t_lo = xi, ti
        if direction >= 0 and hi - xi > tol:  # down from the high
            if direction == 1:
                out.append(t_hi)
            direction, lo, t_lo = -1, xi, ti
        elif direction <= 0 and xi - lo > tol:  # up from the low
            if direction == -1:
                out.append(t_lo)
            direction, hi, t_hi = 1, xi, ti
    return np.array(out)


def count_turns(
    t: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    *,
    tol: float = TURN_PATH_TOL,
    merge_s: float = TURN_MERGE_S,
) -> dict[str, int]:
    """The paper's smoothness measure: reversals of x, of y, and distinct turning instants.

    The paper counts sign changes of ẋ and ẏ; a reversal of x by more than ``tol`` each
    way is the same on a path that moves, and ignores a contact's creep (:data:`TURN_PATH_TOL`).
    """
    tx = reversals(t, x, tol)
    ty = reversals(t, y, tol)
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
        "status": res.status,  # the outcome, or "target not reached: …" (RunResult.status)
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
        out["turns"] = count_turns(t, q[:, Q.X], q[:, Q.Y])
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
    out["reached"] = reached(errors)  # = res.reached; res.status names the parts missed
    out["settle_time_s"] = settle
    starts = window_starts(res, settle)  # the hold window per error key (nhmm.windows)
    out["window"] = {
        k: {**window_stats(t, err[k], s, sc.window.end_s), "from": f}
        for k, (s, f) in starts.items()
    }
    out["settle_threshold"] = SETTLE_THRESHOLD
    out["max_abs"] = {n: float(np.max(np.abs(zeta[:, i]))) for i, n in enumerate(ZETA_NAMES)}
    out["turn_rules"] = {"path_tol_m": TURN_PATH_TOL, "merge_s": TURN_MERGE_S}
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


def path_deviation(path: np.ndarray, reference: np.ndarray) -> float:
    """Largest distance [m] from a point of ``path`` (N, 2) to the polyline ``reference``
    (M, 2): how far the run strays from the reference's path, whatever the timing (a
    governed run traces its kinematic twin's path on another clock).
    """
    from scipy.spatial import cKDTree

    ref = np.asarray(reference, dtype=float)
    pts = np.asarray(path, dtype=float)
    # a run (or its twin) that turned non-finite: only its finite part has a path
    ref = ref[np.all(np.isfinite(ref), axis=1)]
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) == 0:
        return math.nan
    if len(ref) > 1:  # drop repeated vertices (a standstill): their segments have no length
        step = np.hypot(*np.diff(ref, axis=0).T)
        ref = ref[np.concatenate([[True], step > 1e-12])]
    if len(ref) < 2:
        return float(np.max(np.hypot(*(pts - ref[0]).T))) if len(ref) else math.nan
    _, near = cKDTree(ref).query(pts)
    best = np.full(len(pts), np.inf)
    for shift in (-1, 0):  # the segments on either side of the nearest vertex
        i = np.clip(near + shift, 0, len(ref) - 2)
        a, b = ref[i], ref[i + 1]
        ab = b - a
        den = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        u = np.clip(np.einsum("ij,ij->i", pts - a, ab) / den, 0.0, 1.0)
        d = np.hypot(*(pts - (a + u[:, None] * ab)).T)
        best = np.minimum(best, d)
    return float(best.max())


def drift(
    res: RunResult, kin: RunResult, start_s: dict[str, float] | None = None
) -> dict[str, Any]:
    """Final configuration minus the kinematic plant's, per coordinate of the parts present,
    (platform) how far the run's path strays from the twin's (:func:`path_deviation`), and
    ``window``: the distance to the twin per error key over the summary's windows
    (:func:`nhmm.windows.drift_series`, :func:`window_stats`), from ``start_s`` per error
    key (default: the starts :func:`summarize` gives).
    """
    sc = res.scenario
    out: dict[str, Any] = {}
    a, b = res.q[-1], kin.q[-1]
    if sc.platform is not None:
        out["x"] = float(a[Q.X] - b[Q.X])
        out["y"] = float(a[Q.Y] - b[Q.Y])
        out["theta"] = wrap_angle(float(a[Q.THETA] - b[Q.THETA]))
        out["position_m"] = float(np.hypot(out["x"], out["y"]))
        out["path_deviation_m"] = path_deviation(res.q[:, Q.X : Q.Y + 1], kin.q[:, Q.X : Q.Y + 1])
    if sc.arm is not None:
        for i, k in enumerate(("theta1", "theta2", "theta3")):
            out[k] = float(a[Q.THETA1 + i] - b[Q.THETA1 + i])
        out["phi"] = float(a[Q.PHI] - b[Q.PHI])
        out["arm_max_joint_rad"] = float(
            np.max(np.abs(a[Q.THETA1 : Q.THETA3 + 1] - b[Q.THETA1 : Q.THETA3 + 1]))
        )
    if start_s is None:
        start_s = {k: w["start_s"] for k, w in summarize(res)["window"].items()}
    d = drift_series(res, kin)
    out["window"] = {
        k: window_stats(res.t[: len(v)], v, start_s[k], sc.window.end_s) for k, v in d.items()
    }
    return out


def governor_summary(
    sc: Scenario, gov: GovernedController, t_end: float, log: np.ndarray
) -> dict[str, Any]:
    """summary.json ``governor``: the mode, the smallest λ, the law's clock at the end and how
    much longer than its kinematic twin the run took to get as far (``lag_s`` = t − s).
    """
    s_end = float(log[-1, 1])
    out: dict[str, Any] = {
        "mode": "limits" if gov.limits is not None else "fixed",
        "lambda_min": float(np.min(log[:, 0])),
        "clock_s": s_end,
        "lag_s": t_end - s_end,
        "slowdown": t_end / s_end if s_end > 0 else None,
    }
    if gov.limits is not None:
        g = sc.governor
        out["margins"] = {"torque": g.torque_margin, "friction": g.friction_margin}
    return out
