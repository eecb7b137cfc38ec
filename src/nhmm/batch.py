r"""The kinematic plant batched over many initial conditions (numpy, one array op per term).

For sweeps: N platforms under Astolfi's law (eq. 20, any target) stepped together
with the same RK4 as :class:`nhmm.plants.kinematic.KinematicPlant`, and the same
chart (:class:`~nhmm.kinematics.unicycle.PlatformChart`) and law
(:class:`~nhmm.control.astolfi.AstolfiLaw`) evaluated on arrays, so each
trajectory equals the single-run one to rounding (``tests/test_batch.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nhmm.control.astolfi import AstolfiLaw
from nhmm.kinematics.unicycle import PlatformChart


@dataclass(frozen=True)
class BatchResult:
    """Final poses (N, 3) and, if kept, the trajectory (steps + 1, N, 3)."""

    final: np.ndarray
    trajectory: np.ndarray | None


def _rhs(q: np.ndarray, law: AstolfiLaw, chart: PlatformChart) -> np.ndarray:
    """q̇ (N, 3) of N platforms q (N, 3) under Astolfi's law through the chained chart:
    the single-run chart and law, evaluated on arrays (``xp=numpy``).
    """
    qt = q.T
    z = chart.to_chained(qt, xp=np)
    zeta = chart.zeta_from_chained(z, law.inputs(z))
    return np.column_stack(chart.qdot(qt, zeta, xp=np))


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
    chart = PlatformChart(tuple(float(v) for v in target))  # type: ignore[arg-type]
    traj = np.empty((steps + 1, *q.shape)) if keep_trajectory else None
    if traj is not None:
        traj[0] = q
    h2, h6 = 0.5 * dt, dt / 6.0
    for k in range(steps):
        k1 = _rhs(q, law, chart)
        k2 = _rhs(q + h2 * k1, law, chart)
        k3 = _rhs(q + h2 * k2, law, chart)
        k4 = _rhs(q + dt * k3, law, chart)
        q = q + h6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if traj is not None:
            traj[k + 1] = q
    return BatchResult(final=q, trajectory=traj)
