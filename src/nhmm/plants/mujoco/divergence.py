"""MuJoCo's diverged-state warnings, turned into :class:`~nhmm.errors.SimulationError`.

When qpos, qvel, qacc or ctrl turn non-finite or huge, MuJoCo warns, resets
the state (or zeroes the control) and goes on; a run would then report the
reset state as its result. The plant counts these warnings and stops.
"""

from __future__ import annotations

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
    (or whose clock went back): it names what MuJoCo found non-finite or huge."""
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
