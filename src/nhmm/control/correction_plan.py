r"""A correction plan of the arm's chained system (ż1 = u1, ż2 = u2, ż3 = z2 u1, ż4 = z3 u1):
segments that each move one input on a quintic clock, landing exactly on an aim in
(z2, z3, z4). The derivation (Δ = e4/(z3 + e3/2), w = e3/Δ, the pre-move d0) is in
:mod:`nhmm.control.ncs_correcting`, which re-plans them from the measured state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nhmm.compiled import jitable
from nhmm.control.ncs_polynomial import quintic
from nhmm.kinematics.chart import Vec

jitable(quintic)  # the segments' clock, compiled into segments_inputs's callers too

D0_STEPS = 40
"""Magnitudes of the pre-move d0 tried, log-spaced from 1e-6 rad to d_max (both signs): the
swing a correction needs shrinks like sqrt(error), so small errors want small moves."""
PHI_WEIGHT = 0.05
"""Weight of the φ moves against the z2 swing when choosing d0 (both in chained units)."""


@jitable
def segments_inputs(p: np.ndarray, at: int, n: int, t: float) -> tuple:
    """(u1, u2, u̇1, u̇2) at time t [s] into the plan of the ``n`` segments (duration [s],
    Δz1, Δz2) from ``p[at]``, each on a quintic clock; 0 after the last.
    """
    t0 = 0.0
    for k in range(n):
        T, d1, d2 = p[at + 3 * k], p[at + 3 * k + 1], p[at + 3 * k + 2]
        if t < t0 + T:
            _, sp, spp = quintic((t - t0) / T)
            return d1 * sp / T, d2 * sp / T, d1 * spp / T**2, d2 * spp / T**2
        t0 += T
    return 0.0, 0.0, 0.0, 0.0


@dataclass(frozen=True)
class Correction:
    """A correction plan: segments (duration [s], Δz1, Δz2), each on a quintic clock."""

    segments: tuple[tuple[float, float, float], ...]

    @property
    def T(self) -> float:
        """Duration [s] of the whole plan (its segments' sum)."""
        return sum(s[0] for s in self.segments)

    def inputs(self, t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """Chained inputs (u1, u2) and their rates at time t [s] into the plan
        (:func:`segments_inputs`).
        """
        segs = np.array([v for s in self.segments for v in s], dtype=float)
        u1, u2, u1d, u2d = segments_inputs(segs, 0, len(self.segments), float(t))
        return (u1, u2), (u1d, u2d)

    def end(self, z: Vec) -> list[float]:
        """The chained state the plan ends in from z (the segments' exact effect)."""
        z1, z2, z3, z4 = (float(v) for v in z)
        for _, d1, d2 in self.segments:
            z1, z3, z4 = z1 + d1, z3 + z2 * d1, z4 + z3 * d1 + z2 * d1 * d1 / 2.0
            z2 += d2
        return [z1, z2, z3, z4]


PEAK = 15.0 / 8.0
"""Peak of the quintic clock's rate σ'(τ) (at τ = 1/2): a segment moving Δ in T peaks at
15Δ/(8T)."""


def correction(
    z: Vec, aim: Vec, T: float, d_max: float, rate_max: float = float("inf")
) -> Correction:
    """The correction from chained state z to (aim[1], aim[2], aim[3]) (module doc).

    Each of its segments lasts T / (number of segments), or longer where that would move
    a chained input faster than ``rate_max`` (peak 15|Δ|/(8 T_seg)): large corrections
    (after a first law that left the arm far off) are slowed, small ones are not.
    """
    z2, z3, z4 = float(z[1]), float(z[2]), float(z[3])
    best: tuple[float, float, float, float] | None = None
    mags: list[float] = (
        np.logspace(-6.0, np.log10(max(d_max, 1e-6)), D0_STEPS).tolist() if d_max > 0 else []
    )
    for d0 in [0.0, *(sign * m for m in mags for sign in (1.0, -1.0))]:
        z3b = z3 + z2 * d0
        z4b = z4 + z3 * d0 + z2 * d0 * d0 / 2.0
        e3, e4 = aim[2] - z3b, aim[3] - z4b
        den = z3b + e3 / 2.0
        if abs(e4) < 1e-15 or abs(den) < 1e-9:
            continue
        delta = e4 / den
        w = e3 / delta
        cost = abs(w - aim[1]) + PHI_WEIGHT * (abs(d0) + abs(delta))
        if best is None or cost < best[0]:
            best = (cost, d0, delta, w)
    moves: list[tuple[float, float]]
    if best is None:  # already there in z3, z4: only z2 to set
        moves = [(0.0, aim[1] - z2)]
    else:
        _, d0, delta, w = best
        moves = [(d0, 0.0)] if d0 else []
        moves += [(0.0, w - z2), (delta, 0.0), (0.0, aim[1] - w)]
    T_seg = T / len(moves)
    return Correction(
        tuple((max(T_seg, PEAK * max(abs(d1), abs(d2)) / rate_max), d1, d2) for d1, d2 in moves)
    )
