"""Kinematics of the whole robot: q̇ = G(q) ζ over the configuration of nhmm.state."""

from __future__ import annotations

import math
from math import cos, sin

from nhmm.compiled import jitable
from nhmm.kinematics.chart import Vec
from nhmm.kinematics.ncs_arm import GearRatios


@jitable
def robot_qdot(
    q: Vec, v: float, w: float, e1: float, e2: float, a2: float, a3: float
) -> tuple[float, float, float, float, float, float, float, float]:
    """q̇ = G(q) ζ (8 numbers) at q (8,) for ζ = (v, w, η1, η2) and the gear ratios a2, a3:
    the one definition, compiled into the kinematic plant's native path
    (:mod:`nhmm.plants.kinematic_native`) and called as Python by :func:`qdot`.
    """
    th, t1, t2 = q[2], q[3], q[4]
    c1 = cos(t1)
    return (
        v * cos(th),
        v * sin(th),
        w,
        e1,
        a2 * sin(t1) * e2,
        a3 * sin(t2) * c1 * e2,
        c1 * cos(t2) * e2,
        e2,
    )


def qdot(q: Vec, zeta: Vec, ratios: GearRatios) -> list[float]:
    """q̇ = G(q) ζ without building G (the hot path of the kinematic plant): :func:`robot_qdot`."""
    v, w, e1, e2 = zeta
    return list(robot_qdot(q, v, w, e1, e2, ratios.a2, ratios.a3))


@jitable
def state_ok(q: Vec, zeta: Vec, has_arm: bool) -> bool:
    """:func:`nhmm.run_plan.check_state`'s test as a flag, for the compiled loops: q (8,)
    and ζ (4,) finite, and (with an arm) θ1, θ2 inside the arm's chart (−π/2, π/2).
    """
    for v in q:
        if not math.isfinite(v):
            return False
    for v in zeta:
        if not math.isfinite(v):
            return False
    h = 0.5 * math.pi
    return not has_arm or (-h < q[3] < h and -h < q[4] < h)
