"""Where Astolfi's arm law (7.1) breaks on the mujoco plant, and what moves it.

Runs the 7.1 Astolfi scenario on the arm alone (no platform) on the mujoco
plant for several Km, with the controller reading θ2, θ3 at the joints or at
the gear wheels, and with the default or stiffer gear trains and contacts,
and prints the onset: the first time after 0.3 s at which the tracking error
|ζ − ζr| exceeds 0.01 rad/s, and x1 = φ − φ* there; then the final error
when the law is stopped (``x1_deadband``) before its onset. The README's Dynamics
section quotes this table. Run: ``.venv/bin/python benchmarks/astolfi_onset.py``
(about 15 s).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nhmm.control.dynamic import ExactLinearization
from nhmm.controllers import build_controller, initial_q
from nhmm.plants import make_plant
from nhmm.run import simulate
from nhmm.scenario import Scenario, load_scenario, parse_scenario
from nhmm.state import ARM_Q

ROOT = Path(__file__).resolve().parents[1]
T_MAX = 8.0
E_ONSET = 0.01


def arm_scenario(feedback: str, km: float = 200.0, x1_deadband: float | None = None) -> Scenario:
    """7.1 Astolfi with the arm alone, the given feedback, Km and (optional) x1 deadband."""
    data = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_astolfi.toml").model_dump()
    data["platform"] = None
    data["mujoco"]["arm_feedback"] = feedback
    data["dynamics"]["Km"] = km
    if x1_deadband is not None:
        data["arm"]["controller"]["x1_deadband"] = x1_deadband
        data["arm"]["controller"]["restarts"] = 0  # stopped there: the paper's law, no restart
    return parse_scenario(data)


def onset(km: float, feedback: str, stiff: bool) -> tuple[float | None, float | None]:
    sc = arm_scenario(feedback, km)
    ctrl = build_controller(sc)
    plant = make_plant("mujoco", sc)
    if stiff:  # gear trains at constant impedance 0.9999, contacts at 0.99 .. 0.9999
        m = plant.model
        m.eq_solimp[:, 0] = m.eq_solimp[:, 1]
        m.pair_solimp[:, 0], m.pair_solimp[:, 1] = 0.99, 0.9999
    assert isinstance(plant.dynamic, ExactLinearization)
    q0 = initial_q(sc)
    plant.reset(q0, ctrl.reference(0.0, q0)[0])
    dt = sc.integration.dt
    chart = ctrl.arm.chart
    try:
        for _ in range(round(T_MAX / dt)):
            plant.step(ctrl, dt)
            if plant.t < 0.3:
                continue
            z = plant.zeta
            zr, _ = ctrl.reference(plant.t, plant.q_feedback, z)
            if np.max(np.abs(z - zr)) > E_ONSET:
                return plant.t, chart.to_chained(plant.q[ARM_Q])[0]
    except Exception:  # a chart error or a MuJoCo divergence is an onset too
        return plant.t, None
    return None, None


def deadband_final_error(delta: float, feedback: str, duration: float = 20.0) -> tuple[str, float]:
    """Final max joint error [rad] of the arm alone on mujoco with x1_deadband = delta."""
    sc = arm_scenario(feedback, x1_deadband=delta)
    res = simulate(sc, plant="mujoco", duration=duration, progress=False)
    err = np.abs(res.q[-1, ARM_Q][:3] - np.asarray(sc.arm.target_rad))
    return res.status, float(err.max())


def main() -> None:
    print(f"{'Km':>6} {'feedback':>12} {'trains':>8} {'onset t [s]':>12} {'x1 there':>10}")
    cases = [(km, "joints", False) for km in (25, 50, 100, 200, 400)]
    cases += [(km, "joints", True) for km in (50, 200, 800)]
    cases += [(200, "gear_wheels", False), (200, "gear_wheels", True)]
    for km, fb, stiff in cases:
        t, x1 = onset(km, fb, stiff)
        ts = "none" if t is None else f"{t:.3f}"
        xs = "-" if x1 is None else f"{x1:+.4f}"
        print(f"{km:>6g} {fb:>12} {'stiff' if stiff else 'default':>8} {ts:>12} {xs:>10}")
    print("\nAstolfi stopped at |x1| <= delta (x1_deadband), Km = 200, 20 s:")
    print(f"{'delta':>6} {'feedback':>12} {'final max joint error [rad]':>28}  status")
    for delta, fb in ((0.7, "joints"), (0.05, "gear_wheels"), (0.03, "gear_wheels")):
        status, err = deadband_final_error(delta, fb)
        print(f"{delta:>6g} {fb:>12} {err:>28.3g}  {status[:60]}")


if __name__ == "__main__":
    main()
