r"""The kinematic plant batched over many initial conditions (numpy, one array op per term).

For sweeps: N platforms under Astolfi's law (eq. 20, any target) stepped together
with the same RK4 as :class:`nhmm.plants.kinematic.KinematicPlant`, so each
trajectory equals the single-run one to rounding (``tests/test_batch.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nhmm.control.astolfi import AstolfiLaw


@dataclass(frozen=True)
class BatchResult:
    """Final poses (N, 3) and, if kept, the trajectory (steps + 1, N, 3)."""

    final: np.ndarray
    trajectory: np.ndarray | None


def _zeta(q: np.ndarray, law: AstolfiLaw, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(v, ω) of Astolfi's law for poses q (N, 3), via the chained chart about ``target``."""
    xt, yt, tht = target
    dx, dy = q[:, 0] - xt, q[:, 1] - yt
    ct, st = np.cos(tht), np.sin(tht)
    xr, yr, thr = ct * dx + st * dy, -st * dx + ct * dy, q[:, 2] - tht
    c, s = np.cos(thr), np.sin(thr)
    z1, z2, z3 = thr, -xr * c - yr * s, -xr * s + yr * c
    p2, p3 = law.p
    live = np.abs(z1) > law.x1_deadband
    safe = np.where(live, z1, 1.0)
    u1 = np.where(live, -law.k * z1, 0.0)
    u2 = np.where(live, p2 * z2 + p3 * z3 / safe, 0.0)
    return -u2 - u1 * z3, u1


def _rhs(q: np.ndarray, law: AstolfiLaw, target: np.ndarray) -> np.ndarray:
    v, w = _zeta(q, law, target)
    return np.column_stack((v * np.cos(q[:, 2]), v * np.sin(q[:, 2]), w))


def simulate_platform_astolfi(
    starts: np.ndarray,
    law: AstolfiLaw,
    *,
    dt: float,
    steps: int,
    target: tuple[float, float, float] = (0.0, 0.0, 0.0),
    keep_trajectory: bool = False,
) -> BatchResult:
    """Run N platforms from ``starts`` (N, 3) [m, m, rad] for ``steps`` RK4 steps of ``dt`` [s]."""
    if law.n != 3:
        raise ValueError(f"the platform's chained form has n = 3, the law has n = {law.n}")
    q = np.array(starts, dtype=float)
    if q.ndim != 2 or q.shape[1] != 3:
        raise ValueError(f"starts must have shape (N, 3), got {q.shape}")
    tgt = np.asarray(target, dtype=float)
    traj = np.empty((steps + 1, *q.shape)) if keep_trajectory else None
    if traj is not None:
        traj[0] = q
    h2, h6 = 0.5 * dt, dt / 6.0
    for k in range(steps):
        k1 = _rhs(q, law, tgt)
        k2 = _rhs(q + h2 * k1, law, tgt)
        k3 = _rhs(q + h2 * k2, law, tgt)
        k4 = _rhs(q + dt * k3, law, tgt)
        q = q + h6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if traj is not None:
            traj[k + 1] = q
    return BatchResult(final=q, trajectory=traj)
