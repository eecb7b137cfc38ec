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
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import StrictBool

from nhmm.compiled import jitable
from nhmm.config_types import ANGLE_RAD, GAIN, POSITION_M, LawConfig, Rng, StrictNum
from nhmm.control import law_numbers
from nhmm.control.base import PartController
from nhmm.control.kernel_part import KernelPart
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.geometry import wrap_angle

jitable(wrap_angle)  # compiled into the step (geometry itself imports nothing of nhmm)


@jitable
def circle_pose(p: np.ndarray, t: float) -> tuple:
    """The reference (x_r, y_r, θ_r, ω_r) at time t; ``p`` = (centre x, y, radius, speed,
    phase, clockwise, K_x, K_y, K_θ).
    """
    cx, cy, r, vr, phase, cw = p[0], p[1], p[2], p[3], p[4], p[5]
    w_r = vr / r
    om_r = -w_r if cw else w_r
    a = phase + om_r * t
    if cw:
        return cx + r * sin(-a), cy + r * cos(a), a, om_r
    return cx + r * sin(a), cy - r * cos(a), a, om_r


@jitable
def circle_reference(
    p: np.ndarray,
    t: float,
    q: np.ndarray,
    zeta: np.ndarray,
    has_zeta: bool,
    zr: np.ndarray,
    zrd: np.ndarray,
) -> int:
    """Kanayama's (v, ω) and its rate (module doc) at t and the pose q into ``zr``, ``zrd``;
    the rate along ``zeta`` if ``has_zeta``, else along ζr. Returns 0.
    """
    vr, kx, ky, kth = p[3], p[6], p[7], p[8]
    xr, yr, a, om_r = circle_pose(p, t)
    # the reference pose in the robot's frame (geometry.PoseFrame.relative)
    c, s = cos(q[2]), sin(q[2])
    dx, dy = xr - q[0], yr - q[1]
    ex, ey = c * dx + s * dy, -s * dx + c * dy
    eth = wrap_angle(a - q[2])
    zr0 = vr * cos(eth) + kx * ex
    zr1 = om_r + vr * (ky * ey + kth * sin(eth))
    zr[0], zr[1] = zr0, zr1
    v, w = (zeta[0], zeta[1]) if has_zeta else (zr0, zr1)
    exd = w * ey - v + vr * cos(eth)
    eyd = -w * ex + vr * sin(eth)
    ethd = om_r - w
    zrd[0] = -vr * sin(eth) * ethd + kx * exd
    zrd[1] = vr * (ky * eyd + kth * cos(eth) * ethd)
    return 0


@dataclass(frozen=True)
class CircleTracking(KernelPart):
    """Kanayama tracking of a circle; its step is :func:`circle_reference`.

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

    kernel_kind: ClassVar[int] = law_numbers.CIRCLE
    """The law's number (:mod:`nhmm.control.law_numbers`)."""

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
        cx, cy = self.center
        nums = [cx, cy, self.radius, self.speed, self.phase, float(self.clockwise)]
        p = np.array([*nums, self.kx, self.ky, self.ktheta], dtype=float)
        object.__setattr__(self, "p", p)  # no chart: the law is in q

    def compiled(self) -> tuple[int, np.ndarray] | None:
        """The law's number and numbers for :mod:`nhmm.control.kernels`."""
        if type(self) is not CircleTracking:  # a subclass may change the law: it is not compiled
            return None
        return self.kernel_kind, self.p

    @property
    def omega_r(self) -> float:
        """The reference's yaw rate [rad/s] (negative when clockwise)."""
        return float(circle_pose(self.p, 0.0)[3])

    def reference_pose(self, t: float) -> tuple[float, float, float]:
        """Reference (x_r, y_r, θ_r) at time t [s]."""
        x, y, a, _ = circle_pose(self.p, t)
        return x, y, a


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
