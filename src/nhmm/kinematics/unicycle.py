r"""Unicycle platform, class (2,0) (paper eq. 3, section 5.1).

Configuration ``q = (x, y, θ)``: axle midpoint [m] and heading [rad];
velocities ``u = (v, ω)`` [m/s, rad/s].

Global chained form, taken in the target's frame: with
:math:`(x_r, y_r, \theta_r)` the pose relative to the target pose,

.. math::
    z_1 = \theta_r,\quad z_2 = -x_r\cos\theta_r - y_r\sin\theta_r,\quad
    z_3 = -x_r\sin\theta_r + y_r\cos\theta_r,\qquad
    u_1 = \omega,\quad u_2 = -v - \omega z_3 .

It is a global diffeomorphism R² × R → R³ (θ is not wrapped), so no chart
errors arise on the platform. The maps take ``xp=numpy`` to act on batches
(``q[0]`` an array of x's, ...): one definition serves the single-run plants
and :mod:`nhmm.batch`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from math import cos, sin
from typing import Any

import numpy as np

from nhmm.geometry import PoseFrame
from nhmm.kinematics.chart import Vec


def G1(theta: float) -> np.ndarray:
    """The platform's admissible velocity basis at heading θ, shape (3, 2): q̇ = G1 (v, ω)."""
    return np.array([[cos(theta), 0.0], [sin(theta), 0.0], [0.0, 1.0]])


@dataclass(frozen=True)
class PlatformChart:
    """Chained chart of the platform about a target pose.

    Args:
        target: Target pose (x [m], y [m], θ [rad]).
    """

    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    n: int = 3
    frame: PoseFrame = field(init=False, repr=False, compare=False)
    """The target's frame (its cos and sin computed once)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", PoseFrame(tuple(self.target)))  # type: ignore[arg-type]

    def relative_pose(self, q: Vec) -> tuple[float, float, float]:
        """Pose of ``q`` in the target's frame."""
        return self.frame.relative(q)

    def to_chained(self, q: Any, *, xp: Any = math) -> list[Any]:
        """Chained state (3,) of platform pose q = (x, y, θ), in the target's frame."""
        xr, yr, thr = self.frame.relative(q)
        c, s = xp.cos(thr), xp.sin(thr)
        return [thr, -xr * c - yr * s, -xr * s + yr * c]

    def from_chained(self, x: Vec) -> list[float]:
        """Platform pose (x, y, θ) of chained state x (the target's frame undone)."""
        thr = x[0]
        c, s = cos(thr), sin(thr)
        xr = -x[1] * c - x[2] * s
        yr = -x[1] * s + x[2] * c
        xt, yt, tht = self.target
        ct, st = cos(tht), sin(tht)
        return [xt + ct * xr - st * yr, yt + st * xr + ct * yr, thr + tht]

    def qdot(self, q: Any, zeta: Any, *, xp: Any = math) -> list[Any]:
        """q̇ = (v cos θ, v sin θ, ω) of the pose q along ζ = (v, ω)."""
        v, w = zeta
        return [v * xp.cos(q[2]), v * xp.sin(q[2]), w]

    def inputs_from_zeta(self, q: Vec, zeta: Vec) -> tuple[float, float]:
        """Chained inputs (u1, u2) of ζ = (v, ω) at q."""
        v, w = zeta
        z3 = self.to_chained(q)[2]
        return w, -v - w * z3

    def zeta_from_inputs(self, q: Any, w: Any, *, xp: Any = math) -> tuple[Any, Any]:
        """(v, ω) of chained inputs w = (u1, u2) at q."""
        return self.zeta_from_chained(self.to_chained(q, xp=xp), w)

    @staticmethod
    def zeta_from_chained(z: Any, w: Any) -> tuple[Any, Any]:
        """(v, ω) that produce the chained inputs w at the chained state z (u2 = −v − ω z3)."""
        u1, u2 = w
        return -u2 - u1 * z[2], u1

    def zeta_from_inputs_dot(self, q: Vec, qdot: Vec, w: Vec, wdot: Vec) -> tuple[float, float]:
        """d(v, ω)/dt of inputs w changing at ``wdot``, along q̇ = ``qdot``."""
        # v = -u2 - u1 z3  =>  v̇ = -u̇2 - u̇1 z3 - u1 ż3, with ż3 = z2 θ̇ (chained form).
        u1, _ = w
        u1d, u2d = wdot
        z = self.to_chained(q)
        z3dot = z[1] * qdot[2]
        return -u2d - u1d * z[2] - u1 * z3dot, u1d
