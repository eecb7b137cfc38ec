"""The governor's clock and its search: :class:`Clock` (s(t), λ(t)), :func:`choose_rate`
(the feasible λ̇ nearest a target), :class:`GovernorLimits` (how λ moves) and each part's
law on its own clock (:func:`part_references`); the derivation is
:mod:`nhmm.control.governor`'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from nhmm.compiled import jitable
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import Vec
from nhmm.state import ARM_Q, ARM_ZETA, NZETA, PLATFORM_Q, PLATFORM_ZETA

PARTS = ("platform", "arm")
"""The parts a governor may put on its clock (``GovernedController.parts``)."""

SEARCH_ITERATIONS = 40
"""Bisection and golden-section steps of :func:`choose_rate` (interval / 1e8)."""


SIGNALS = ("lambda", "lambda_dot", "clock_s")
"""The names of a governor's logged signals (λ, λ̇, s), in order: :meth:`Clock.signals`, a
recorded frame's governor signals (:attr:`nhmm.recording.frames.Frame.governor`)."""


@dataclass
class Clock:
    """s(t) and λ(t): λ linear over each control step from ``t0`` (module doc)."""

    t0: float = 0.0
    s0: float = 0.0
    lam0: float = 1.0
    lam_dot: float = 0.0

    def at(self, t: float) -> tuple[float, float]:
        """(s, λ) at time t [s]."""
        h = t - self.t0
        return self.s0 + h * (self.lam0 + 0.5 * self.lam_dot * h), self.lam0 + self.lam_dot * h

    def start_step(self, t: float, lam_dot: float) -> None:
        """Begin a control step at t with rate λ̇ (λ and s continuous at t)."""
        s, lam = self.at(t)
        self.t0, self.s0, self.lam0, self.lam_dot = t, s, lam, lam_dot

    def signals(self, t: float) -> dict[str, float]:
        """λ, λ̇ and s at t, by the names of :data:`SIGNALS` (for logs and recordings)."""
        s, lam = self.at(t)
        return dict(zip(SIGNALS, (lam, self.lam_dot, s), strict=True))


def evaluate(excess: Any, lam_dot: float) -> float:
    """``excess(λ̇)``: the search's one call of its problem. On the reference path a Python
    callable; compiled code gives a problem of its own type its own evaluation (a numba
    overload: :mod:`nhmm.plants.mujoco.native.govern`, the exact solves as C calls), so the
    searches below are written once for both.
    """
    return float(excess(lam_dot))


def choose_rate(
    lo: float,
    hi: float,
    excess: Callable[[float], float],
    target: float | None = None,
    iterations: int = SEARCH_ITERATIONS,
) -> float:
    """The λ̇ in [lo, hi] with ``excess(λ̇) <= 0`` nearest to ``target`` (default hi), for a
    convex ``excess``; if there is none, the λ̇ that minimizes it (module doc). At most
    ``iterations`` golden-section and as many bisection steps (:func:`nearest_rate`).

    ``excess`` is the largest constraint value minus its limit over all limits.
    """
    goal = hi if target is None else min(max(target, lo), hi)
    return nearest_rate(lo, hi, excess, goal, iterations)


@jitable
def nearest_rate(lo: float, hi: float, excess: Any, goal: float, iterations: int) -> float:
    """:func:`choose_rate` with its target ``goal`` in [lo, hi] (compiled code calls this)."""
    if evaluate(excess, goal) <= 0.0:
        return goal
    # the minimizer of a convex function: golden-section search on [lo, hi]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = evaluate(excess, c), evaluate(excess, d)
    for _ in range(iterations):
        if min(fc, fd) <= 0.0:
            break
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = evaluate(excess, c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = evaluate(excess, d)
    best = c if fc <= fd else d
    if evaluate(excess, best) > 0.0:
        return best  # nothing fits: violate least
    # excess(best) <= 0 < excess(goal): the boundary in between, by bisection
    a, b = best, goal
    for _ in range(iterations):
        mid = 0.5 * (a + b)
        if evaluate(excess, mid) <= 0.0:
            a = mid
        else:
            b = mid
    return a


@jitable
def rate_limits(
    lam: float, lam_min: float, rate: float, dt: float, sigma: float, beta_hat: float,
    brake: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """(lo, hi, braking target, jump flag) of :meth:`.GovernedController.rate_bounds`:
    λ̇ within [lo, hi] keeps λ in [λ_min, 1] and grows at most at ρ (``rate``); the
    braking target keeps λ at or below sqrt(2 β σ) + λ_min, β = min(β̂, ``brake``) / 2
    (inf when σ is); the flag is 1.0 when the jump falls within this step (σ <= λ dt),
    0.0 when not, −1.0 when σ is inf (the flag is left as it was).
    """
    lo = (lam_min - lam) / dt
    hi = max(lo, min(rate, (1.0 - lam) / dt))
    if math.isinf(sigma):
        return lo, hi, math.inf, -1.0
    beta = 0.5 * min(beta_hat, brake)
    cap = math.sqrt(2 * beta * sigma) + lam_min
    return lo, hi, (cap - lam) / dt, 1.0 if sigma <= lam * dt else 0.0


@jitable
def brake_binds(sigma: float, brake: float) -> bool:
    """Whether a known jump σ [s] ahead is near enough for the braking cap to bind: σ finite
    and 2 ``brake`` σ < 1 (the cap sqrt(2 β σ) + λ_min then stays below 1).
    """
    return math.isfinite(sigma) and 2.0 * brake * sigma < 1.0


@jitable
def adapted_brake(beta_hat: float, brake: float, fits: bool) -> float:
    """β̂ after trying λ̇ = −β̂ (``fits``: the limits held): ×1.05 if it fit, ×0.8 if not,
    within [``brake``/100, ``brake``] (:meth:`.GovernedController.adapt_brake`).
    """
    beta = min(beta_hat, brake)
    beta = beta * 1.05 if fits else beta * 0.8
    return min(max(beta, 0.01 * brake), brake)


@jitable
def reprojected(Q: np.ndarray, zr: np.ndarray, moving: np.ndarray, lam_min: float) -> float:
    """The λ whose command λ ζr is nearest the motion ``moving`` in the metric Q (k, k):
    (ζr·Qζ)/(ζr·Qζr), at least λ_min; NaN when ζr·Qζr <= 0
    (:meth:`.GovernedController.reproject`).
    """
    n = zr.shape[0]
    den, num = 0.0, 0.0
    for i in range(n):
        qz = 0.0
        for j in range(n):
            qz += Q[i, j] * zr[j]
        den += zr[i] * qz
        num += moving[i] * qz
    if den <= 0.0:
        return math.nan
    return max(num / den, lam_min)


@dataclass(frozen=True)
class GovernorLimits:
    """How the governor moves λ (module doc).

    Args:
        rate: ρ, the largest λ̇ [1/s], > 0.
        lam_min: Smallest λ, in (0, 1].
        brake: The largest braking rate of λ planned ahead of a known jump [1/s], > 0.
        lam_start: The largest λ(0), in [λ_min, 1] (the plant starts at the largest λ(0) up
            to it whose first step fits).
    """

    rate: float = 2.0
    lam_min: float = 1e-4
    brake: float = 0.5
    lam_start: float = 1.0

    def __post_init__(self) -> None:
        for name in ("rate", "brake"):
            if not (getattr(self, name) > 0):
                raise ControllerSetupError(
                    f"governor {name} = {getattr(self, name)!r}: must be > 0"
                )
        if not (0 < self.lam_min <= 1):
            raise ControllerSetupError(f"governor lam_min = {self.lam_min!r}: allowed (0, 1]")
        if not (self.lam_min <= self.lam_start <= 1):
            raise ControllerSetupError(
                f"governor lambda_start = {self.lam_start!r}: allowed [lambda_min, 1]"
                f" = [{self.lam_min!r}, 1]"
            )


def clock_mask(parts: tuple[str, ...]) -> np.ndarray:
    """Shape (4,): 1 on the ζ rows of ``parts`` (those on the clock), 0 on the others."""
    m = np.zeros(NZETA)
    for name, rows in (("platform", PLATFORM_ZETA), ("arm", ARM_ZETA)):
        if name in parts:
            m[rows] = 1.0
    return m


def part_references(
    laws: tuple[Any, Any],
    parts: tuple[str, ...],
    t: float,
    s: float,
    q: Vec,
    zeta: Vec | None,
) -> tuple[np.ndarray, np.ndarray]:
    """(ζr, ζ̇r) of the (platform, arm) ``laws``, each at its own clock (s for ``parts``,
    else t), shape (4,) each; with ``zeta`` None ζ̇r is along the part's own ζr.
    """
    zr, zrd = np.empty(NZETA), np.empty(NZETA)
    for name, part, qs, zs in (
        ("platform", laws[0], PLATFORM_Q, PLATFORM_ZETA),
        ("arm", laws[1], ARM_Q, ARM_ZETA),
    ):
        clock = s if name in parts else t
        r, d = part.reference(clock, q[qs], None if zeta is None else zeta[zs])
        zr[zs], zrd[zs] = r, d
    return zr, zrd
