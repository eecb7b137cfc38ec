"""A study law's keys that are not scenario keys: ``platform_law`` / ``arm_law`` (a law by
kind, table or Python ``module:name``) and ``hold_after_plan_s`` (the hold window from the
end of the law's plan, a margin [s]).

``hold_after_plan_s``. An open-loop law steers along a plan and then holds (u = 0): its
errors mean something only once the plan has ended. On a governed run the plan ends later
than its nominal length, by the governor's slowdown, which depends on the start. A fixed
``window.start_s`` either begins inside some starts' plans or wastes the others' hold, so a
study law may say ``hold_after_plan_s = 1.0`` instead: its row's window
(``summary.window.<key>.*``) runs from the run's own plan end plus that margin to the end
of the run, for every part (as ``window.start_s`` does), with ``from`` =
``"plan end + <margin> s (study)"``.

The plan end is the first logged instant at which the law's clock (the governor's clock
``s``; the run's time on an ungoverned run) reaches the plan's length: ``duration`` for
``sinusoidal``, the first plan's ``T`` for the plan kinds of :data:`nhmm.windows.PLAN_KINDS`.
With two parts on plans, the later end. A plan that does not end within the run leaves
an empty window (``n`` = 0, the figures None): no figure is better than one taken inside
the plan. Only the study's rows change: a run's own summary.json (``nhmm run``,
``record_worst``) keeps the scenario's window.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm.errors import ScenarioError
from nhmm.windows import PART_KEYS, PLAN_KINDS, window_stats

if TYPE_CHECKING:
    from nhmm.result import RunResult
    from nhmm.scenario import Scenario

HOLD_KEY = "hold_after_plan_s"
"""The study law key: the margin [s] after the plan's end at which the window starts."""
MAX_MARGIN_S = 1e4
"""Largest margin [s] allowed."""


def plan_length_s(cfg: Any) -> float | None:
    """The length [s, on the law's clock] of a part controller's (first) plan; None: the
    law has no plan.
    """
    if cfg.kind == "sinusoidal":
        return float(cfg.duration)
    if cfg.kind in PLAN_KINDS:
        return float(cfg.T)
    return None


def plan_lengths(sc: Scenario) -> list[float]:
    """The plan lengths [s] of the scenario's parts that steer on a plan."""
    parts = [getattr(sc, part) for part in PART_KEYS]
    lengths = [plan_length_s(p.controller) for p in parts if p is not None]
    return [x for x in lengths if x is not None]


def split_hold(
    given: dict[str, Any], source: str, label: str
) -> tuple[dict[str, Any], float | None]:
    """A study law's overrides without :data:`HOLD_KEY`, and its margin [s] (None: not given).

    Raises:
        ScenarioError: The margin is not a number in [0, 1e4], or the law also sets
            ``window.start_s``.
    """
    if HOLD_KEY not in given:
        return given, None
    over = {k: v for k, v in given.items() if k != HOLD_KEY}
    value = given[HOLD_KEY]
    where = f"{source}: key 'laws.{label}.{HOLD_KEY}' = {value!r}"
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not ok or not 0.0 <= float(value) <= MAX_MARGIN_S:
        raise ScenarioError(f"{where}: allowed a number of seconds in [0, {MAX_MARGIN_S:g}]")
    if "window.start_s" in over:
        raise ScenarioError(f"{where}: the law also sets 'window.start_s'; give one of them")
    return over, float(value)


def check_hold(sc: Scenario, margin: float | None, source: str, label: str) -> None:
    """Refuse a margin on a law none of whose parts steers on a plan.

    Raises:
        ScenarioError: ``margin`` is given and no part's law has a plan.
    """
    if margin is not None and not plan_lengths(sc):
        kinds = [getattr(sc, p).controller.kind for p in PART_KEYS if getattr(sc, p)]
        raise ScenarioError(
            f"{source}: key 'laws.{label}.{HOLD_KEY}': the law's parts {kinds} have no plan; "
            f"allowed only with a part on 'sinusoidal' or one of {list(PLAN_KINDS)}"
        )


def plan_end_s(res: RunResult) -> float:
    """The run time [s] at which the last of its parts' plans ends (inf: not in the run)."""
    ends = []
    for length in plan_lengths(res.scenario):
        if res.governor is None:
            end = float(res.t[0]) + length
            ends.append(end if end <= res.t[-1] else np.inf)
            continue
        idx = np.nonzero(res.governor[:, 1] >= length * (1.0 - 1e-9))[0]
        ends.append(float(res.t[idx[0]]) if len(idx) else np.inf)
    return max(ends)


def hold_windows(res: RunResult, summary: dict[str, Any], margin: float) -> dict[str, Any]:
    """``summary`` with its ``window`` taken from the plan's end + ``margin`` [s] on."""
    from nhmm.controllers import build_platform
    from nhmm.metrics import finite_or_none
    from nhmm.targets import errors

    sc = res.scenario
    start = plan_end_s(res) + margin
    err = errors(sc, build_platform(sc), res.t, res.q)
    note = f"plan end + {margin:g} s (study)"
    if not np.isfinite(start):
        note += "; the plan did not end in the run"
    window = {
        k: {**window_stats(res.t, err[k], start, sc.window.end_s), "from": note}
        for k in summary["window"]
    }
    return {**summary, "window": finite_or_none(window)}


LAW_KEYS = {"platform_law": "platform.controller", "arm_law": "arm.controller"}
"""A study law's keys that name a part's law (the others are dotted overrides)."""


def split_laws(
    given: dict[str, Any], source: str, label: str
) -> tuple[dict[str, Any], dict[str, str]]:
    """A study law's overrides, with ``platform_law`` / ``arm_law`` turned into them (a
    registered kind: its table ``{kind = ...}`` with the law's defaults; a table: the
    part's whole controller table) or kept apart as Python laws (``module:name``,
    imported here so that a bad one fails when the study is loaded).

    Raises:
        ScenarioError: A Python law cannot be imported, or the value is none of these.
    """
    from nhmm.controllers import law_from_spec

    over = {k: v for k, v in given.items() if k not in LAW_KEYS}
    python: dict[str, str] = {}
    for key, table in LAW_KEYS.items():
        value = given.get(key)
        where = f"{source}: key 'laws.{label}.{key}'"
        if isinstance(value, str) and ":" in value:
            law_from_spec(value, where)
            python[key] = value
        elif isinstance(value, str):
            over[table] = {"kind": value}
        elif isinstance(value, dict):
            over[table] = value
        elif value is not None:
            raise ScenarioError(
                f"{where} = {value!r}: a registered kind, a law table or module:name"
            )
    return over, python
