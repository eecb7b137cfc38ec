"""The motors of the mujoco plant, and the PI velocity servo that can drive them.

Motor order (the order of ζ's active entries and of ``ctrl`` written here):
left wheel, right wheel (platform), joint 1, gear 1 input wheel (arm).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.settings import ServoGains
from nhmm.state import Z


class Motors:
    """The model's motors: actuator ids, driven dofs, control ranges; and a PI servo.

    Args:
        model: The compiled model.
        index: Its named indices.
        gains: The servo's PI gains (used only when the plant runs the servo).
    """

    def __init__(self, model: mujoco.MjModel, index: ModelIndex, gains: ServoGains) -> None:
        self.n, self.gains = index, gains
        self.table = self._table()
        """(actuator, dof, kp, ki) per motor."""
        self.actuators = [a for a, _, _, _ in self.table]
        self.ctrl_range = [tuple(model.actuator_ctrlrange[a]) for a in self.actuators]
        self.names = [model.actuator(a).name for a in self.actuators]
        self._integral = np.zeros(4)

    def reset(self) -> None:
        """Forget the servo's integral."""
        self._integral[:] = 0.0

    def _table(self) -> list[tuple[int, int, float, float]]:
        n, g = self.n, self.gains
        out: list[tuple[int, int, float, float]] = []
        if n.has_platform:
            out += [(n.wheel_act[j], n.wheel_v[j], g.wheel_kp, g.wheel_ki) for j in range(2)]
        if n.has_arm:
            out.append((n.arm_act[0], n.joint_v[0], g.joint1_kp, g.joint1_ki))
            out.append((n.arm_act[1], n.jv("gear1_input_wheel"), g.input_kp, g.input_ki))
        return out

    def rates(self, zeta: np.ndarray, rolling_radius: float | None) -> np.ndarray:
        """Joint rates of the motors (left, right wheel, joint 1, gear 1 input) for ζ;
        ``rolling_radius`` [m] of the wheels is needed when the model has the platform.
        """
        n = self.n
        out: list[float] = []
        if n.has_platform:
            assert rolling_radius is not None
            r, b = rolling_radius, n.half_track
            out += [(zeta[Z.V] - b * zeta[Z.OMEGA]) / r, (zeta[Z.V] + b * zeta[Z.OMEGA]) / r]
        if n.has_arm:
            out += [zeta[Z.ETA1], zeta[Z.ETA2]]
        return np.array(out)

    def servo(self, d: mujoco.MjData, rate_ref: np.ndarray, h: float) -> None:
        """PI on the motor rates, with conditional integration (no wind-up while saturated)."""
        for j, (act, dof, kp, ki) in enumerate(self.table):
            err = rate_ref[j] - d.qvel[dof]
            lo, hi = self.ctrl_range[j]
            tau = kp * err + ki * (self._integral[j] + err * h)
            if lo < tau < hi or (tau >= hi and err < 0) or (tau <= lo and err > 0):
                self._integral[j] += err * h
            d.ctrl[act] = min(max(kp * err + ki * self._integral[j], lo), hi)
