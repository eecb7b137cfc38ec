"""Small planar geometry helpers shared by the laws, the plants and the metrics.

One convention for angles: wrapped to (−π, π].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from math import atan2, pi
from typing import Any

import numpy as np

TWO_PI = 2 * pi


def wrap_angle(a: float) -> float:
    """Angle wrapped to (−π, π] [rad]."""
    a = (a + pi) % TWO_PI - pi
    return pi if a == -pi else a


def wrap_angles(a: np.ndarray) -> np.ndarray:
    """:func:`wrap_angle` of every element of ``a`` [rad], to (−π, π]."""
    w = (np.asarray(a, dtype=float) + pi) % TWO_PI - pi
    return np.where(w == -pi, pi, w)


@dataclass(frozen=True)
class PoseFrame:
    """The planar frame of a pose (x [m], y [m], θ [rad]), its cos θ and sin θ kept.

    Args:
        pose: (x, y, θ) of the frame in the world.
    """

    pose: tuple[float, float, float]
    c: float = field(init=False, repr=False)
    s: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "c", math.cos(self.pose[2]))
        object.__setattr__(self, "s", math.sin(self.pose[2]))

    def relative(self, q: Any) -> tuple[Any, Any, Any]:
        """Pose ``q`` = (x, y, θ) in this frame: (x_r, y_r, θ − θ_frame), θ not wrapped.

        ``q``'s entries may be arrays (q[0] all x's, ...) for batches.
        """
        xt, yt, tht = self.pose
        dx, dy = q[0] - xt, q[1] - yt
        ct, st = self.c, self.s
        return ct * dx + st * dy, -st * dx + ct * dy, q[2] - tht


def relative_pose(q: Any, target: Any) -> tuple[Any, Any, Any]:
    """Pose ``q`` = (x, y, θ) in the frame of the pose ``target`` (:meth:`PoseFrame.relative`)."""
    return PoseFrame(tuple(target)).relative(q)


def yaw_of(quat: Any) -> float:
    """Rotation about z [rad] of a unit quaternion (w, x, y, z) (MuJoCo's order)."""
    w, x, y, z = quat
    return atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
