"""Settings and limits of the mujoco plant, one definition each (no MuJoCo import).

The scenario validator (:mod:`nhmm.scenario`) reads them for its ``[mujoco]``
section, so they live apart from the plant that needs MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, get_args

MAX_TIMESTEP = 0.001
"""Largest physics step [s]: MuJoCo wants ≥ 2 steps per solref time constant (2 ms here)."""
MIN_TIMESTEP = 1e-5
"""Smallest physics step [s]: below it the 0.3 s settling alone takes > 3e4 steps per run."""


def apply_timestep(model: Any, timestep: float | None, train_stiffness: float = 1.0) -> None:
    """Set ``model``'s physics step (None: keep the model's), refusing a step outside
    [:data:`MIN_TIMESTEP`, :data:`MAX_TIMESTEP`] or one that the gear trains' solref time
    constant (``[perturbation] train_stiffness`` shortens it) spans fewer than twice.
    """
    from nhmm.errors import NhmmError

    if timestep is not None:
        if not (MIN_TIMESTEP <= timestep <= MAX_TIMESTEP):
            raise NhmmError(
                f"timestep {timestep!r} s: allowed is {MIN_TIMESTEP} <= timestep <= "
                f"{MAX_TIMESTEP} s (two steps per 2 ms solref time constant of the contacts "
                "and gear trains)"
            )
        model.opt.timestep = timestep
    trains = float(min(model.eq_solref[:, 0])) if model.neq else float("inf")
    h = model.opt.timestep
    if trains < 2.0 * h:
        raise NhmmError(
            f"perturbation.train_stiffness = {train_stiffness!r}: the gear trains' solref "
            f"time constant {trains:.3g} s is below two physics steps ({h:g} s each); "
            f"allowed is train_stiffness <= {train_stiffness * (trains / (2.0 * h)) ** 2:.3g}"
        )


ArmFeedback = Literal["joints", "gear_wheels"]
"""Where the arm's kinematic controller reads θ2 and θ3 (``[mujoco] arm_feedback``)."""
ARM_FEEDBACK: dict[str, str] = {
    "joints": "θ2, θ3 from the joint angles (encoders on the links)",
    "gear_wheels": "θ2, θ3 from the gear sin-wheels that drive them (before the trains)",
}
"""Each :data:`ArmFeedback` with what it means."""
assert tuple(ARM_FEEDBACK) == get_args(ArmFeedback)


@dataclass(frozen=True)
class ServoGains:
    """PI velocity servo per motor: τ = kp (q̇r − q̇) + ki ∫(q̇r − q̇) dt.

    Units: kp [N m s/rad], ki [N m/rad]. Defaults keep kp·h/I well below 1 for the
    model's inertias at h = 0.5 ms (explicit torque control of small inertias is
    unstable otherwise); ``[mujoco.servo]`` takes its defaults from here.
    """

    wheel_kp: float = 5.0
    wheel_ki: float = 50.0
    joint1_kp: float = 2.0
    joint1_ki: float = 20.0
    input_kp: float = 0.2
    input_ki: float = 2.0


def substeps(h: float, dt: float) -> int:
    """Physics steps of ``h`` [s] per control step ``dt`` [s]; refuses a dt that is no
    whole multiple of h (:class:`nhmm.errors.NhmmError`).
    """
    from nhmm.errors import NhmmError

    k = round(dt / h)
    if k < 1 or abs(k * h - dt) > 1e-9 * dt:
        raise NhmmError(
            f"the mujoco plant needs its control step {dt} s to be a whole multiple of the "
            f"model timestep {h} s"
        )
    return k
