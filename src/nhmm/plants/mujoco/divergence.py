"""MuJoCo's diverged-state warnings, turned into :class:`~nhmm.errors.SimulationError`.

When qpos, qvel, qacc or ctrl turn non-finite or huge, MuJoCo warns, resets
the state (or zeroes the control) and goes on; a run would then report the
reset state as its result. The plant counts these warnings and stops.
"""

from __future__ import annotations

import math
from typing import NoReturn

import mujoco

from nhmm.errors import SimulationError

UNSTABLE = [
    int(w)
    for w in (
        mujoco.mjtWarning.mjWARN_BADQPOS,
        mujoco.mjtWarning.mjWARN_BADQVEL,
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADCTRL,
    )
]
"""MuJoCo's warnings for a diverged state or control (it resets or zeroes and goes on)."""

_WHICH = {
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "position (qpos)",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "velocity (qvel)",
    int(mujoco.mjtWarning.mjWARN_BADQACC): "acceleration (qacc)",
    int(mujoco.mjtWarning.mjWARN_BADCTRL): "control (ctrl)",
}


def unstable_count(d: mujoco.MjData) -> int:
    """How many diverged-state warnings MuJoCo has raised on ``d`` so far."""
    return sum(d.warning[w].number for w in UNSTABLE)


def diverged(d: mujoco.MjData, t0: float, counted: int) -> SimulationError:
    """The error for a step from ``t0`` after which ``d`` holds more warnings than ``counted``
    (or whose clock went back): it names what MuJoCo found non-finite or huge.
    """
    found = [
        f"{_WHICH[w]} (warning index {d.warning[w].lastinfo})"
        for w in UNSTABLE
        if d.warning[w].number
    ]
    what = ", ".join(found) if found else "a state it reset (its clock went back)"
    return SimulationError(
        f"MuJoCo found a non-finite or huge {what} in the step from t = {t0:.6g} s and would "
        "reset the state and go on; the run stops here"
    )


def stop_diverged(d: mujoco.MjData, t0: float, counted: int) -> NoReturn:
    """Raise :func:`diverged`'s error for the step from ``t0``, the data's clock put back at
    ``t0`` (MuJoCo may have reset the data).
    """
    err = diverged(d, t0, counted)
    d.time = t0
    raise err


TIP_OVER_RAD = math.radians(30.0)
"""A chassis tilted more than this has tipped over (it rests pitched 7.6e-5 rad)."""
COS_TIP = math.cos(TIP_OVER_RAD)
"""The cosine of :data:`TIP_OVER_RAD` (the compiled checks compare the chassis' z-z entry)."""


def check_upright(d: mujoco.MjData, chassis: int) -> None:
    """Stop a run whose platform tipped over: the chassis' z axis more than
    :data:`TIP_OVER_RAD` from the vertical (the platform's chart assumes it upright; a
    flipped chassis reads as θ + π and −v, and the run would go on from there).
    """
    cos_tilt = float(d.xmat[chassis, 8])
    if cos_tilt < COS_TIP:
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))
        raise SimulationError(
            f"the platform tipped over (chassis tilted {tilt:.0f} deg from upright, more "
            f"than {math.degrees(TIP_OVER_RAD):.0f}); the run stops here"
        )
