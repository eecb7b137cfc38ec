r"""Homogeneous ρ-exponential time-varying feedback for an n-state chained system.

Sources: R. T. M'Closkey, R. M. Murray, "Exponential stabilization of driftless nonlinear
control systems using homogeneous feedback", IEEE TAC 42(5):614–628, 1997 (the method: make
a smooth time-varying stabilizer homogeneous of degree zero in a dilation adapted to the
Lie brackets; then asymptotic stability is exponential in the homogeneous norm ρ), applied
to the chained structure of :mod:`nhmm.control.samson` in the way P. Morin, C. Samson,
"Control of nonlinear chained systems: from the Routh–Hurwitz stability criterion to
time-varying exponential stabilizers", IEEE TAC 45(1):141–146, 2000 (INRIA RR 3126, 1997)
describe. The stored literature holds only the papers' abstracts; the law below is
derived here and tested in ``tests/test_homogeneous.py``.

Dilation and norm (paper's ordering ẋ1 = u1, ẋ2 = u2, ẋ_i = x_{i−1} u1): weights
r = (1, 1, 2, …, n−1), δ_λ x = (λ^{r_1} x_1, …, λ^{r_n} x_n), and

.. math:: \rho(x) = \Big(\sum_i |x_i|^{2p/r_i}\Big)^{1/(2p)},\qquad 2p = 2\,\mathrm{lcm}(r),

(for n = 3: (x1⁴ + x2⁴ + x3²)^{1/4}, M'Closkey–Murray's), smooth away from 0;
ρ_y is the same norm of (0, x2, …, xn). The law:

.. math::
    u_1 = -k_1 x_1 + k_h\,\rho_y(x)\sin\omega t,\qquad
    u_2 = -\sum_{i\ \mathrm{even}} k_i\,|u_1|\,\frac{x_i}{\rho^{\,i-1}}
          -\sum_{i\ \mathrm{odd}} k_i\,u_1\,\frac{x_i}{\rho^{\,i-1}},

u1 and u2 are homogeneous of degree 1, so the closed loop is homogeneous of degree 0:
x(t; δ_λ x0) = δ_λ x(t; x0) exactly, and the period map P commutes with δ_λ. An
asymptotically stable degree-0 periodic system is ρ-exponentially stable
(M'Closkey–Murray): ρ(x(t)) ≤ C ρ(x0) e^{−λ t}. The rate λ is the period map's, taken on
the dilation-normalized state: :func:`period_map_rate` iterates x ← δ_{1/ρ(P x)} P x and
returns −ln(ρ(P x)/ρ(x)) / (2π/ω) at its fixed shape. u is continuous (at 0 too: |u| ≤ C ρ)
and smooth off {0} ∪ {u1 = 0} (the |u1| of :mod:`nhmm.control.samson`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from nhmm.compiled import jitable
from nhmm.control import law_numbers
from nhmm.control.registry import PartSetup, law
from nhmm.control.samson import ChainLaw, Gain, Poles, SamsonConfig, chain_feedback, chain_inputs
from nhmm.kinematics.chart import Vec


def weights(n: int) -> np.ndarray:
    """Dilation weights r = (1, 1, 2, …, n−1), shape (n,)."""
    return np.array([1, *range(1, n)], dtype=int)


@jitable
def norm_rate(x: np.ndarray, start: int, r: np.ndarray, two_p: float, xd: np.ndarray) -> tuple:
    """(ρ, ρ̇ along ẋ = ``xd``) of x[start:] for weights r (ρ_y: start 1), computed scaled
    by m = max |x_i|^{1/r_i} (no overflow); (0, 0) at 0, where ρ is not differentiable
    (the law does not need it there). ``two_p`` = 2 lcm(r).
    """
    n = x.shape[0]
    m = 0.0
    for i in range(start, n):
        m = max(m, abs(x[i]) ** (1.0 / r[i]))
    if m == 0.0:
        return 0.0, 0.0
    acc = 0.0
    for i in range(start, n):
        acc += (x[i] / m ** r[i]) ** (two_p / r[i])
    big_r = acc ** (1.0 / two_p)
    rate = 0.0
    for i in range(start, n):
        si = x[i] / m ** r[i]
        rate += big_r ** (1 - two_p) * si ** (two_p / r[i] - 1) * m ** (1.0 - r[i]) / r[i] * xd[i]
    return m * big_r, rate


@jitable
def norm(x: np.ndarray, start: int, r: np.ndarray, two_p: float) -> float:
    """ρ of x[start:] for weights r, as :func:`norm_rate` computes it (without its rate)."""
    n = x.shape[0]
    m = 0.0
    for i in range(start, n):
        m = max(m, abs(x[i]) ** (1.0 / r[i]))
    if m == 0.0:
        return 0.0
    acc = 0.0
    for i in range(start, n):
        acc += (x[i] / m ** r[i]) ** (two_p / r[i])
    return m * acc ** (1.0 / two_p)


def homogeneous_norm(x: Vec, r: Vec, *, grad: bool = True) -> tuple[float, np.ndarray]:
    """(ρ(x), ∇ρ(x)) for weights r (:func:`norm_rate`; ∇ρ its rates along the axes, 0 at
    x = 0, empty when ``grad`` is False).
    """
    xa, ra = np.asarray(x, dtype=float), np.asarray(r, dtype=float)
    two_p = 2.0 * math.lcm(*(int(v) for v in r))
    e = np.eye(xa.size) if grad else np.zeros((0, xa.size))
    rho = norm_rate(xa, 0, ra, two_p, np.zeros(xa.size))[0]
    return rho, np.array([norm_rate(xa, 0, ra, two_p, ei)[1] for ei in e])


@jitable
def homogeneous_eval(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """(u1, u2, u̇1, u̇2) of the homogeneous law (module doc) along ẋ = ``xd``; 0 at x = 0;
    ``p[p[2]:]`` = (k1, kh, ω, 2p, r_1..r_n, k_2..k_n).
    """
    o = int(p[2])
    n = x.shape[0]
    k1, kh, om, two_p = p[o], p[o + 1], p[o + 2], p[o + 3]
    r = p[o + 4 : o + 4 + n]
    rho, g = norm_rate(x, 0, r, two_p, xd)
    if rho == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    rho_y, g_y = norm_rate(x, 1, r, two_p, xd)
    sn, cs = math.sin(om * t), math.cos(om * t)
    u1 = -k1 * x[0] + kh * rho_y * sn
    du1 = -k1 * xd[0] + kh * (g_y * sn + rho_y * om * cs)
    u2, du2 = chain_feedback(p, o + 4 + n, x, xd, u1, du1, rho, g)
    return u1, u2, du1, du2


@jitable
def homogeneous_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """The homogeneous law's (u1, u2) at time t [s] and chained state x: the lines of
    :func:`homogeneous_eval` that u takes, without the rates (the same numbers, at about
    half the powers).
    """
    o = int(p[2])
    n = x.shape[0]
    k1, kh, om, two_p = p[o], p[o + 1], p[o + 2], p[o + 3]
    r = p[o + 4 : o + 4 + n]
    rho = norm(x, 0, r, two_p)
    if rho == 0.0:
        return 0.0, 0.0
    u1 = -k1 * x[0] + kh * norm(x, 1, r, two_p) * math.sin(om * t)
    return u1, chain_inputs(p, o + 4 + n, x, u1, rho)


@jitable
def homogeneous_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt of the homogeneous law along ẋ = ``xd`` (off x = 0 and u1 = 0)."""
    _, _, du1, du2 = homogeneous_eval(p, t, x, xd)
    return du1, du2


class HomogeneousConfig(SamsonConfig):
    """Keys of :class:`HomogeneousLaw` (``kind = "homogeneous"``): those of
    :class:`SamsonConfig` (kh multiplies ρ_y here), with kh = 2 and default
    poles −2, −4, …, −2(n−1).

    Defaults chosen by the period-map rate (docs/literature.md): for n = 4, kh = 2 with
    poles −2, −4, −6 gives λ = 0.26/s, against 0.015/s for kh = 1, poles −1, −2, −3.
    """

    key: ClassVar[str] = "homogeneous"
    pole_scale: ClassVar[float] = 2.0

    kind: Literal["homogeneous"] = "homogeneous"  # type: ignore[assignment]
    kh: Gain = Field(default=2.0, description="amplitude gain of h = kh ρ_y sin(ωt)")
    poles: Poles = Field(
        default_factory=list,
        description="the n-1 roots of the σ-chain's polynomial, all < 0; [] = -2, -4, ..",
    )


class HomogeneousLaw(ChainLaw):
    """The degree-0 homogeneous time-varying feedback (module doc); its step is
    :func:`homogeneous_u`, :func:`homogeneous_du`.

    Args:
        n: Number of chained states, >= 3.
        config: Gains.
    """

    kernel_kind: ClassVar[int] = law_numbers.HOMOGENEOUS

    def __init__(self, n: int, config: HomogeneousConfig | None = None) -> None:
        super().__init__(n, config or HomogeneousConfig())
        self.r = weights(n)

    def rho(self, x: Vec) -> float:
        """The homogeneous norm ρ(x)."""
        return homogeneous_norm(x, self.r, grad=False)[0]

    def dilate(self, lam: float, x: Vec) -> np.ndarray:
        """δ_λ x."""
        return np.asarray(x, dtype=float) * lam**self.r

    def kernel_numbers(self) -> list[float]:
        """(k1, kh, ω, 2p, r_1..r_n, k_2..k_n) of :func:`homogeneous_eval`."""
        c = self.config
        two_p = 2.0 * math.lcm(*(int(v) for v in self.r))
        return [c.k1, c.kh, c.omega, two_p, *map(float, self.r), *self.k]


@law("homogeneous", part="both", config=HomogeneousConfig)
def build_homogeneous(cfg: HomogeneousConfig, setup: PartSetup) -> HomogeneousLaw:
    """M'Closkey–Murray homogeneous time-varying feedback, exponential in the norm ρ."""
    return HomogeneousLaw(setup.chart.n, cfg)


def period_map_rate(
    law: HomogeneousLaw,
    flow: Callable[[HomogeneousLaw, np.ndarray, float, float], np.ndarray],
    x0: Vec,
    *,
    periods: int = 40,
) -> float:
    """The ρ-exponential rate λ [1/s] of the period map (module doc).

    Args:
        law: The law.
        flow: flow(law, x, t0, t1) -> x(t1) of the closed loop from x at t0.
        x0: Any start with ρ > 0.
        periods: Iterations; the last ratio is returned.
    """
    period = 2 * math.pi / law.config.omega
    x = law.dilate(1.0 / law.rho(x0), x0)
    ratio = 1.0
    for k in range(periods):
        xe = flow(law, x, k * period, (k + 1) * period)
        ratio = law.rho(xe)  # ρ(x) = 1
        x = law.dilate(1.0 / ratio, xe)
    return -math.log(ratio) / period
