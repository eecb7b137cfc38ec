"""Kinematics of the whole robot: q̇ = G(q) ζ over the configuration of nhmm.state."""

from __future__ import annotations

from math import cos, sin

from nhmm.kinematics.chart import Vec
from nhmm.kinematics.ncs_arm import GearRatios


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
