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

from nhmm.control.registry import PartSetup, law
from nhmm.control.samson import ChainLaw, Gain, Poles, SamsonConfig, chain_feedback
from nhmm.kinematics.chart import Vec


def weights(n: int) -> np.ndarray:
    """Dilation weights r = (1, 1, 2, …, n−1), shape (n,)."""
    return np.array([1, *range(1, n)], dtype=int)


def homogeneous_norm(x: Vec, r: Vec, *, grad: bool = True) -> tuple[float, np.ndarray]:
    """(ρ(x), ∇ρ(x)) for weights r; computed scaled by m = max |x_i|^{1/r_i} (no overflow).

    Scalar arithmetic (n is small: this is several times faster than numpy here). ∇ρ is 0
    at x = 0 (ρ is not differentiable there; the law does not need it), and empty when
    ``grad`` is False.
    """
    xs = [float(v) for v in x]
    rs = [int(v) for v in r]
    m = max(abs(v) ** (1.0 / w) for v, w in zip(xs, rs, strict=True))
    if m == 0.0:
        return 0.0, np.zeros(len(xs) if grad else 0)
    two_p = 2 * math.lcm(*rs)
    s = [v / m**w for v, w in zip(xs, rs, strict=True)]
    big_r = math.fsum(si ** (two_p // w) for si, w in zip(s, rs, strict=True)) ** (1.0 / two_p)
    if not grad:
        return m * big_r, np.zeros(0)
    g = [
        big_r ** (1 - two_p) * si ** (two_p // w - 1) * m ** (1.0 - w) / w
        for si, w in zip(s, rs, strict=True)
    ]
    return m * big_r, np.asarray(g)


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
    """The degree-0 homogeneous time-varying feedback (module doc).

    Args:
        n: Number of chained states, >= 3.
        config: Gains.
    """

    def __init__(self, n: int, config: HomogeneousConfig | None = None) -> None:
        super().__init__(n, config or HomogeneousConfig())
        self.r = weights(n)

    def rho(self, x: Vec) -> float:
        """The homogeneous norm ρ(x)."""
        return homogeneous_norm(x, self.r, grad=False)[0]

    def dilate(self, lam: float, x: Vec) -> np.ndarray:
        """δ_λ x."""
        return np.asarray(x, dtype=float) * lam**self.r

    def _eval(self, t: float, x: np.ndarray, xdot: np.ndarray | None) -> tuple[float, ...]:
        c = self.config
        want = xdot is not None
        rho, grad = homogeneous_norm(x, self.r, grad=want)
        if rho == 0.0:
            return 0.0, 0.0, 0.0, 0.0
        y = x.copy()
        y[0] = 0.0
        rho_y, grad_y = homogeneous_norm(y, self.r, grad=want)
        sn, cs = math.sin(c.omega * t), math.cos(c.omega * t)
        u1 = -c.k1 * x[0] + c.kh * rho_y * sn
        pw = self.r[1:].astype(float)  # ρ^{−(i−1)} for i = 2..n: the weights r_2..r_n
        s = rho**-pw
        if xdot is None:
            du1 = 0.0
            scale = np.vstack([s, np.zeros_like(s)])
        else:
            du1 = -c.k1 * xdot[0] + c.kh * (float(grad_y @ xdot) * sn + rho_y * c.omega * cs)
            scale = np.vstack([s, -pw * s / rho * float(grad @ xdot)])
        u2, du2 = chain_feedback(x, xdot, u1, du1, self.k, scale)
        return u1, u2, du1, du2

    def u(self, t: float, x: Vec) -> tuple[float, float]:
        """(u1, u2) at time t [s] and chained state x (relative to the target)."""
        u1, u2, _, _ = self._eval(t, np.asarray(x, dtype=float), None)
        return u1, u2

    def du(self, t: float, x: Vec, xdot: Vec) -> tuple[float, float]:
        """d(u1, u2)/dt along ẋ (off x = 0 and u1 = 0)."""
        _, _, du1, du2 = self._eval(t, np.asarray(x, dtype=float), np.asarray(xdot, dtype=float))
        return du1, du2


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
