"""The hold window of a run's errors: its figures, where it starts per part, the ``[window]``.

A figure taken at one instant can flatter a law (a correcting law is at its aim at each
tick and swings in between), so summary.json gives each part's error over a window of
time as well (:func:`window_stats`: max, RMS, median; ``nhmm.metrics`` re-exports it).
The window runs from the part's *hold start* to the end of the run:

* a part driven by a plan (``ncs_polynomial``, ``ncs_iterative``, and the first plan of
  ``ncs_correcting``): the end of that plan, T, on the law's clock (on a governed run,
  the first logged instant at which the law's clock reaches T);
* a feedback law without a plan (``astolfi``, ``astolfi_correcting``,
  ``zhang_hirschorn``, ``circle``): the part's settle time
  (:data:`nhmm.metrics.SETTLE_THRESHOLD`); a part that never settles gets the whole run.

The scenario's ``[window]`` table sets ``start_s`` (and ``end_s``) for every part.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, model_validator

from nhmm.geometry import wrap_angles
from nhmm.state import Q

if TYPE_CHECKING:
    from nhmm.result import RunResult

PART_KEYS = {
    "platform": ("platform_position_m", "platform_heading_rad"),
    "arm": ("arm_max_joint_rad",),
}
"""The error keys of summary.json ``errors`` (and ``window``) per part."""

PLAN_KINDS = ("ncs_polynomial", "ncs_iterative", "ncs_correcting")
"""Controller kinds whose hold starts at the end of their (first) plan, at T."""

_TIME = Annotated[float, Strict(), Field(ge=0.0, le=1e5, allow_inf_nan=False)]


class WindowConfig(BaseModel):
    """The scenario's ``[window]``: the hold window of the errors' window metrics."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)

    start_s: _TIME | None = Field(
        default=None,
        description="first instant of every part's window [s]; default per part: the end "
        "of its plan, or its settle time for a feedback law (nhmm.windows)",
    )
    end_s: _TIME | None = Field(
        default=None, description="last instant of the window [s]; default the end of the run"
    )

    @model_validator(mode="after")
    def _ordered(self) -> WindowConfig:
        if self.start_s is not None and self.end_s is not None and not self.end_s > self.start_s:
            raise ValueError(f"end_s = {self.end_s} must be > start_s = {self.start_s}")
        return self


def window_stats(
    t: np.ndarray, err: np.ndarray, start_s: float, end_s: float | None = None
) -> dict[str, float | int | None]:
    """An error over a window of time: its max, RMS and median, not its value at one instant.

    Args:
        t: Sample times [s], shape (N,), increasing (the run's log, uniform ``log_dt``).
        err: The error at those times (any unit), shape (N,).
        start_s: First instant of the window [s] (inclusive).
        end_s: Last instant [s] (inclusive); None for the end of the log.

    Returns:
        ``max``, ``rms`` (root of the mean square over the samples; on a uniform log this
        is the time RMS to within one sample's weight), ``median``, the window's
        ``start_s`` and ``end_s`` and the number of samples ``n``. With no sample in the
        window the three figures are None; a non-finite sample makes them NaN.
    """
    t = np.asarray(t, dtype=float)
    err = np.asarray(err, dtype=float)
    stop = float(t[-1]) if end_s is None else float(end_s)
    inside = (t >= start_s) & (t <= stop)
    e = err[inside]
    out: dict[str, float | int | None] = {"start_s": float(start_s), "end_s": stop, "n": len(e)}
    if len(e) == 0:
        out.update(max=None, rms=None, median=None)
        return out
    out.update(
        max=float(np.max(e)),
        rms=float(np.sqrt(np.mean(e * e))),
        median=float(np.median(e)),
    )
    return out


def _clock_reaches(res: RunResult, T: float) -> float:
    """First logged time [s] at which the law's clock reaches T (a governed run's clock lags)."""
    if res.governor is None:
        return T
    idx = np.nonzero(res.governor[:, 1] >= T * (1.0 - 1e-9))[0]
    return float(res.t[idx[0]]) if len(idx) else float(res.t[-1])


def window_starts(res: RunResult, settle: dict[str, float | None]) -> dict[str, tuple[float, str]]:
    """Per error key of the parts present: the window's start [s] and where it comes from.

    Args:
        res: The run (its scenario, log times and governor clock).
        settle: Settle time [s] per error key (None: never), as summary.json ``settle_time_s``.

    Returns:
        error key -> (start [s], ``"scenario"`` | ``"plan end"`` | ``"settle"`` |
        ``"run start (never settled)"``).
    """
    sc = res.scenario
    out: dict[str, tuple[float, str]] = {}
    for part, keys in PART_KEYS.items():
        cfg = getattr(sc, part)
        if cfg is None:
            continue
        ctrl = cfg.controller
        for key in keys:
            if sc.window.start_s is not None:
                out[key] = (sc.window.start_s, "scenario")
            elif ctrl.kind in PLAN_KINDS:
                out[key] = (_clock_reaches(res, ctrl.T), "plan end")
            elif settle.get(key) is not None:
                out[key] = (float(settle[key]), "settle")  # type: ignore[arg-type]
            else:
                out[key] = (float(res.t[0]), "run start (never settled)")
    return out


def drift_series(res: RunResult, kin: RunResult) -> dict[str, np.ndarray]:
    """The run's configuration minus its kinematic twin's at each logged instant, per error key:
    platform position distance [m] and |heading difference| [rad], arm max |Δθ_i| [rad].

    Both logs have the same instants (the same duration and ``log_dt``); where they
    differ in length the common prefix is used.
    """
    n = min(len(res.t), len(kin.t))
    a, b = res.q[:n], kin.q[:n]
    out: dict[str, np.ndarray] = {}
    if res.scenario.platform is not None:
        out["platform_position_m"] = np.hypot(a[:, Q.X] - b[:, Q.X], a[:, Q.Y] - b[:, Q.Y])
        out["platform_heading_rad"] = np.abs(wrap_angles(a[:, Q.THETA] - b[:, Q.THETA]))
    if res.scenario.arm is not None:
        d = a[:, Q.THETA1 : Q.THETA3 + 1] - b[:, Q.THETA1 : Q.THETA3 + 1]
        out["arm_max_joint_rad"] = np.max(np.abs(d), axis=1)
    return out
