"""Each correction of a correcting arm law on mujoco: its starting error and where it lands.

How docs/arm_hold.md ("Why a correction did not halve") was measured. A correcting law
(``feedback_7_1_arm``'s ``ncs_correcting``, ``hybrid_7_1_arm``'s ``astolfi_correcting``)
is run on the mujoco plant from a given start to a given target; every decision of its
:class:`nhmm.control.ncs_correcting.Corrector` is logged: the error at that tick, whether a
correction starts (its segments) or the arm is held (the band). The error a short time
after each tick is printed beside it, so a landing measured while the arm still moves
shows as such. The largest joint error over 20 s to the end is the window figure.

    .venv/bin/python benchmarks/landings.py                          # bundled target
    .venv/bin/python benchmarks/landings.py --pair 8 --T 0.5 2.0     # a study pair, two T
    .venv/bin/python benchmarks/landings.py --law hybrid --pair 8 --strikes 2
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np

from nhmm.bundled import package_data, resolve_scenario
from nhmm.control import ncs_correcting as nc
from nhmm.kinematics.ncs_arm import max_joint_error
from nhmm.metrics import window_stats
from nhmm.outputs import run_errors
from nhmm.run import simulate
from nhmm.scenario import load_scenario

LAWS = {"feedback": "feedback_7_1_arm", "hybrid": "hybrid_7_1_arm"}
AFTER_S = (0.1, 0.3)
"""How long after a tick [s] the error is printed beside it (the arm still moving or not)."""


def study_pair(sample: int) -> tuple[list[float], list[float]]:
    """Start and target [deg] of a sample of studies/arm_targets_7_1.toml."""
    from nhmm.study.spec import load_study

    plan = load_study(package_data("studies") / "arm_targets_7_1.toml")
    run = next(r for r in plan.runs if r.sample == sample)
    return list(run.params["arm.start_deg"]), list(run.params["arm.target_deg"])


def landings(
    law: str, start_deg: list[float], target_deg: list[float], T: float, duration: float
) -> dict[str, Any]:
    """The corrector's decisions on one mujoco run (module doc) and the window 20 s–end."""
    log: list[dict[str, Any]] = []
    inner = nc.Corrector.at_step

    def at_step(self: nc.Corrector, t: float, q: Any) -> bool:
        busy = self._corr is not None and t < self._t_corr + self._corr.T * (1.0 - 1e-9)
        n, changed = self.corrections, inner(self, t, q)
        if not busy:
            new = self.corrections > n
            if new or not log or not log[-1]["held"]:
                segs = [[round(d, 4), a, b] for d, a, b in self._corr.segments] if new else []
                err = max_joint_error(q, self.target)
                log.append({"t": t, "err": err, "held": not new, "band": self._band, "segs": segs})
        return changed

    sc = load_scenario(resolve_scenario(LAWS[law]))
    sc = sc.with_overrides(
        {"arm.start_deg": start_deg, "arm.target_deg": target_deg, "arm.controller.T_correct": T}
    )
    nc.Corrector.at_step = at_step  # type: ignore[method-assign]
    try:
        res = simulate(sc, plant="mujoco", duration=duration, progress=False)
    finally:
        nc.Corrector.at_step = inner  # type: ignore[method-assign]
    e = run_errors(res)["arm_max_joint_rad"]
    for d in log:
        d["after"] = {
            f"{a:g}": float(e[min(np.searchsorted(res.t, d["t"] + a), len(e) - 1)]) for a in AFTER_S
        }
    return {"law": law, "T_correct": T, "log": log, "window": window_stats(res.t, e, 20.0)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", choices=sorted(LAWS), default="feedback")
    ap.add_argument("--pair", type=int, help="a sample of studies/arm_targets_7_1.toml")
    ap.add_argument("--T", type=float, nargs="+", default=[2.0], help="T_correct [s]")
    ap.add_argument("--strikes", type=int, default=nc.STRIKES, help="the floor's STRIKES")
    ap.add_argument("--duration", type=float, default=25.0, help="simulated [s], > 20")
    args = ap.parse_args(argv)
    pair = study_pair(args.pair) if args.pair is not None else ([-10.0] * 3, [10.0] * 3)
    nc.STRIKES = args.strikes
    for T in args.T:
        out = landings(args.law, *pair, T, args.duration)
        print(json.dumps({"pair": args.pair, "strikes": args.strikes, **out}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
