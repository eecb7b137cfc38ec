"""Small planar geometry helpers shared by the laws, the plants and the metrics.

One convention for angles: wrapped to (−π, π].
"""

from __future__ import annotations

import math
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


def relative_pose(q: Any, target: Any, *, xp: Any = math) -> tuple[Any, Any, Any]:
    """Pose ``q`` = (x, y, θ) in the frame of the pose ``target``: (x_r, y_r, θ − θ_t).

    The heading difference is not wrapped (the chained charts use it as it is). With
    ``xp=numpy``, ``q`` may hold arrays (q[0] all x's, ...) for batches."""
    xt, yt, tht = target
    dx, dy = q[0] - xt, q[1] - yt
    ct, st = xp.cos(tht), xp.sin(tht)
    return ct * dx + st * dy, -st * dx + ct * dy, q[2] - tht


def yaw_of(quat: Any) -> float:
    """Rotation about z [rad] of a unit quaternion (w, x, y, z) (MuJoCo's order)."""
    w, x, y, z = quat
    return atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
