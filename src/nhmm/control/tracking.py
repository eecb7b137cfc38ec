r"""Trajectory tracking of the platform: Kanayama et al.'s law on a circle.

Law: Y. Kanayama, Y. Kimura, F. Miyazaki, T. Noguchi, "A stable tracking
control method for an autonomous mobile robot", IEEE ICRA 1990, pp. 384–389.
With the reference pose (x_r, y_r, θ_r) and velocities (v_r, ω_r), and the
error in the robot's frame

.. math:: e_x = c\,\Delta x + s\,\Delta y,\quad e_y = -s\,\Delta x + c\,\Delta y,
          \quad e_\theta = \theta_r - \theta,

.. math:: v = v_r \cos e_\theta + K_x e_x,\qquad
          \omega = \omega_r + v_r (K_y e_y + K_\theta \sin e_\theta).

Error dynamics (used for ζ̇r): ė_x = ω e_y − v + v_r cos e_θ,
ė_y = −ω e_x + v_r sin e_θ, ė_θ = ω_r − ω, with the actual (v, ω).

The reference here is a circle of radius R about ``center`` run at speed
v_r counter-clockwise (clockwise for v_r's sign flipped via ``clockwise``),
starting at the bottom of the circle heading +x (rotated by ``phase``).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import cos, sin
from typing import Annotated, Literal

import numpy as np
from pydantic import StrictBool

from nhmm.config_types import ANGLE_RAD, GAIN, POSITION_M, LawConfig, Rng, StrictNum
from nhmm.control.base import PartController
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.geometry import relative_pose, wrap_angle
from nhmm.kinematics.chart import Vec


@dataclass(frozen=True)
class CircleTracking(PartController):
    """Kanayama tracking of a circle.

    Args:
        center: Circle centre (x, y) [m].
        radius: Radius [m], > 0.
        speed: Reference speed v_r [m/s], > 0.
        phase: Angle of the reference's start on the circle [rad]; 0 = the point
            below the centre, heading +x.
        clockwise: Run the circle clockwise.
        kx: Gain K_x [1/s], > 0.
        ky: Gain K_y [1/m²], > 0.
        ktheta: Gain K_θ [1/m], > 0.
    """

    center: tuple[float, float]
    radius: float
    speed: float
    phase: float = 0.0
    clockwise: StrictBool = False
    kx: float = 2.0
    ky: float = 4.0
    ktheta: float = 4.0

    def __post_init__(self) -> None:
        for name in ("radius", "speed", "kx", "ky", "ktheta"):
            if not (getattr(self, name) > 0):
                raise ControllerSetupError(
                    f"circle tracking {name} = {getattr(self, name)!r}: must be > 0"
                )

    def compiled(self) -> tuple[int, np.ndarray] | None:
        """The law's number and numbers for :mod:`nhmm.control.kernels`."""
        if type(self) is not CircleTracking:  # a subclass may change the law: it is not compiled
            return None
        from nhmm.control.law_numbers import CIRCLE

        cx, cy = self.center
        p = [cx, cy, self.radius, self.speed, self.phase, float(self.clockwise)]
        return CIRCLE, np.array([*p, self.kx, self.ky, self.ktheta], dtype=float)

    @property
    def omega_r(self) -> float:
        """The reference's yaw rate [rad/s] (negative when clockwise)."""
        w = self.speed / self.radius
        return -w if self.clockwise else w

    def reference_pose(self, t: float) -> tuple[float, float, float]:
        """Reference (x_r, y_r, θ_r) at time t [s]."""
        a = self.phase + self.omega_r * t
        cx, cy = self.center
        r = self.radius
        if self.clockwise:
            return cx + r * sin(-a), cy + r * cos(a), a
        return cx + r * sin(a), cy - r * cos(a), a

    def _errors(self, t: float, q: Vec) -> tuple[float, float, float]:
        ex, ey, eth = relative_pose(self.reference_pose(t), q)  # the reference in the robot's frame
        return ex, ey, wrap_angle(eth)

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """(v, ω) of Kanayama's law on the pose error to the circle's point at time t."""
        ex, ey, eth = self._errors(t, q)
        vr = self.speed
        return vr * cos(eth) + self.kx * ex, self.omega_r + vr * (
            self.ky * ey + self.ktheta * sin(eth)
        )

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the tracking law at t and q, along ζ where given (else along q̇ = G ζr)."""
        ex, ey, eth = self._errors(t, q)
        vr = self.speed
        zr = (
            vr * cos(eth) + self.kx * ex,
            self.omega_r + vr * (self.ky * ey + self.ktheta * sin(eth)),
        )
        v, w = zr if zeta is None else zeta
        exd = w * ey - v + vr * cos(eth)
        eyd = -w * ex + vr * sin(eth)
        ethd = self.omega_r - w
        vdot = -vr * sin(eth) * ethd + self.kx * exd
        wdot = vr * (self.ky * eyd + self.ktheta * cos(eth) * ethd)
        return zr, (vdot, wdot)


class CircleConfig(LawConfig):
    """The ``circle`` law's keys (scenario table ``[platform.controller]``)."""

    kind: Literal["circle"]
    center: tuple[POSITION_M, POSITION_M]
    radius: Annotated[StrictNum, Rng(1e-3, 1e3)]
    speed: Annotated[StrictNum, Rng(1e-3, 100.0)]
    phase: ANGLE_RAD = 0.0
    clockwise: StrictBool = False
    kx: GAIN = 2.0
    ky: GAIN = 4.0
    ktheta: GAIN = 4.0


@law("circle", part="platform", config=CircleConfig, time_reference=True)
def build_circle(cfg: CircleConfig, setup: PartSetup) -> PartController:
    """Kanayama tracking of a circle (a reference in time)."""
    return CircleTracking(
        cfg.center, cfg.radius, cfg.speed, cfg.phase, cfg.clockwise, cfg.kx, cfg.ky, cfg.ktheta
    )
