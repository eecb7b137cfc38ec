"""Kinematics of the whole robot: q̇ = G(q) ζ over the configuration of nhmm.state."""

from __future__ import annotations

from math import cos, sin

import numpy as np

from nhmm.kinematics.chart import Vec
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.state import NQ, NZETA, Q, Z


def G(q: Vec, ratios: GearRatios) -> np.ndarray:
    """Admissible velocity basis of the robot, shape (8, 4): q̇ = G(q) ζ (block-diagonal)."""
    g = np.zeros((NQ, NZETA))
    th, t1, t2 = q[Q.THETA], q[Q.THETA1], q[Q.THETA2]
    g[Q.X, Z.V] = cos(th)
    g[Q.Y, Z.V] = sin(th)
    g[Q.THETA, Z.OMEGA] = 1.0
    g[Q.THETA1, Z.ETA1] = 1.0
    g[Q.THETA2, Z.ETA2] = ratios.a2 * sin(t1)
    g[Q.THETA3, Z.ETA2] = ratios.a3 * sin(t2) * cos(t1)
    g[Q.PHI, Z.ETA2] = cos(t1) * cos(t2)
    g[Q.RHO, Z.ETA2] = 1.0
    return g


def qdot(q: Vec, zeta: Vec, ratios: GearRatios) -> list[float]:
    """q̇ = G(q) ζ without building G (the hot path of the kinematic plant)."""
    th, t1, t2 = q[2], q[3], q[4]
    v, w, e1, e2 = zeta
    c1 = cos(t1)
    return [
        v * cos(th),
        v * sin(th),
        w,
        e1,
        ratios.a2 * sin(t1) * e2,
        ratios.a3 * sin(t2) * c1 * e2,
        c1 * cos(t2) * e2,
        e2,
    ]
