"""Each part's target and its error to it: one definition for metrics and recordings.

The platform's target is its fixed pose, or for circle tracking the tracked
reference's pose at time t; the arm's is θ*. Errors: the platform's position
error [m] and wrapped heading error [rad], each arm joint's signed error and
the largest magnitude over the joints [rad].
"""

from __future__ import annotations

import numpy as np

from nhmm.control.base import PartController
from nhmm.control.tracking import CircleTracking
from nhmm.geometry import wrap_angles
from nhmm.scenario import Scenario
from nhmm.state import Q


def platform_target(sc: Scenario, controller: PartController, t: float) -> tuple[float, ...]:
    """The platform's target pose at time t: fixed, or the tracked reference's pose."""
    assert sc.platform is not None
    if isinstance(controller, CircleTracking):
        return controller.reference_pose(t)
    return tuple(sc.platform.target)


def platform_target_series(sc: Scenario, controller: PartController, t: np.ndarray) -> np.ndarray:
    """The platform's target pose at each time of ``t`` (N,), shape (N, 3)."""
    return np.array([platform_target(sc, controller, float(ti)) for ti in t]).reshape(-1, 3)


def errors(
    sc: Scenario, platform: PartController, t: np.ndarray, q: np.ndarray
) -> dict[str, np.ndarray]:
    """Errors to the targets at times ``t`` (N,) for configurations ``q`` (N, 8), by name.

    Keys: ``platform_position_m``, ``platform_heading_rad`` (the platform's), and
    ``theta1_rad`` .. ``theta3_rad`` (signed), ``arm_max_joint_rad`` (the arm's); each (N,).
    """
    out: dict[str, np.ndarray] = {}
    t = np.atleast_1d(t)
    q = np.atleast_2d(q)
    if sc.platform is not None:
        tgt = platform_target_series(sc, platform, t)
        out["platform_position_m"] = np.hypot(q[:, Q.X] - tgt[:, 0], q[:, Q.Y] - tgt[:, 1])
        out["platform_heading_rad"] = np.abs(wrap_angles(q[:, Q.THETA] - tgt[:, 2]))
    if sc.arm is not None:
        err = q[:, Q.THETA1 : Q.THETA3 + 1] - np.asarray(sc.arm.target_rad)
        for i in range(3):
            out[f"theta{i + 1}_rad"] = err[:, i]
        out["arm_max_joint_rad"] = np.max(np.abs(err), axis=1)
    return out
