"""When a part has reached its target, and how a run's status says so.

One vocabulary for :attr:`nhmm.result.RunResult.status` and summary.json's ``status``
(:func:`nhmm.metrics.summarize` takes it from the run): ``"ok"``, ``"target not reached:
…"``, or the reason the run stopped early.
"""

from __future__ import annotations

from typing import Any

REACH_TOLERANCE = {
    "platform_position_m": 1e-3,
    "platform_heading_rad": 1e-3,
    "arm_max_joint_rad": 1e-3,
}
"""A part has reached its target when each of its final errors is at most this."""


def reached(errors: dict[str, float]) -> dict[str, dict[str, Any]]:
    """Per part: whether its final errors are within :data:`REACH_TOLERANCE`, and the tolerances.

    A non-finite error never counts as reached.
    """
    out: dict[str, dict[str, Any]] = {}
    for part in ("platform", "arm"):
        keys = [k for k in errors if k.startswith(part)]
        if keys:
            out[part] = {
                "reached": all(errors[k] <= REACH_TOLERANCE[k] for k in keys),
                "tolerance": {k: REACH_TOLERANCE[k] for k in keys},
            }
    return out


def status(outcome: str, errors: dict[str, float]) -> str:
    """A run's status from how it ended (``"ok"``: it went its duration) and its final
    errors: the outcome of a run that stopped early; for a completed run ``"ok"``, or
    ``"target not reached: <key> = <final> > <tolerance>; …"`` for each error missed.
    """
    if outcome != "ok":
        return outcome
    missed = [
        f"{k} = {errors[k]:.3g} > {REACH_TOLERANCE[k]:g}"
        for r in reached(errors).values()
        if not r["reached"]
        for k in r["tolerance"]
        if not errors[k] <= REACH_TOLERANCE[k]
    ]
    return "target not reached: " + "; ".join(missed) if missed else "ok"
