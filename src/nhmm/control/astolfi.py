r"""Astolfi's discontinuous feedback for an n-state chained system (paper eqs. 13–16).

.. math::
    u_1 = -k x_1,\qquad
    u_2 = \sum_{i=2}^{n} p_i \frac{x_i}{x_1^{\,i-2}},\qquad u = 0 \text{ at } x_1 = 0 .

With :math:`\xi_i = x_i / x_1^{i-2}` the closed loop is :math:`\dot\xi = \Lambda\xi`
(eq. 15). :func:`place_poles` picks :math:`p_2..p_n` so that Λ has a requested
spectrum.

Numerical safety. As x1 → 0 the law divides the small numbers x_i by the
smaller x1^(i-2). In exact arithmetic ξ stays bounded; in double precision
x_i carries an absolute rounding error of about ε·s (ε = 2.2e-16, s the size
of the coordinates it was computed from, ≈ 1 here), so ξ_n carries ε·s /
|x1|^(n-2), which grows without bound. We therefore apply the theorem's
"u = 0 at x1 = 0" on a band |x1| ≤ δ with

.. math:: \delta = \left(\frac{\varepsilon\, s}{\xi_{tol}}\right)^{1/(n-2)},

ξ_tol = 1e-6 by default: outside the band the rounding noise in every ξ_i is
below ξ_tol. For the arm (n = 4) δ ≈ 1.5e-5; for the platform (n = 3)
δ ≈ 2.2e-10. Inside the band the kinematic system stands still (u = 0), so
the state error left is the one at entry, which has decayed with the
closed-loop rate by then (see the tests).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import polynomial as P

from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chained import chained_rhs
from nhmm.kinematics.chart import ChainedChart, Vec

EPS = float(np.finfo(float).eps)


def lambda_matrix(k: float, p: Vec) -> np.ndarray:
    """Λ of eq. 15, shape (n-1, n-1), for gain k and p = (p2..pn)."""
    m = len(p)
    lam = np.zeros((m, m))
    lam[0, :] = p
    for r in range(1, m):
        lam[r, r - 1] = -k
        lam[r, r] = r * k
    return lam


def place_poles(n: int, k: float, eigenvalues: Vec | None = None) -> np.ndarray:
    r"""Gains p2..pn such that Λ(k, p) has the given spectrum.

    Expanding det(λI − Λ) along its first row gives a polynomial affine in p:

    .. math:: (\lambda - p_2)\prod_{r=1}^{n-2}(\lambda - rk)
              - \sum_{j=1}^{n-2} p_{j+2}\,(-k)^j \prod_{r=j+1}^{n-2}(\lambda - rk),

    so p solves a linear system in the coefficients (no eigenvalue solver).

    Args:
        n: Number of chained states, >= 3.
        k: Gain of u1 = -k x1 [1/s], > 0.
        eigenvalues: Requested spectrum of Λ, length n-1 (complex pairs allowed);
            default all at -2.

    Returns:
        p, shape (n-1,).
    """
    if n < 3:
        raise ControllerSetupError(f"Astolfi needs n >= 3 chained states, got n = {n}")
    if not (k > 0):
        raise ControllerSetupError(f"Astolfi gain k = {k!r}: must be > 0")
    eig = np.full(n - 1, -2.0) if eigenvalues is None else np.asarray(eigenvalues, dtype=complex)
    if eig.shape != (n - 1,):
        raise ControllerSetupError(
            f"Astolfi eigenvalues: need {n - 1} values for n = {n}, got {eig.size}"
        )
    if np.any(eig.real >= 0):
        raise ControllerSetupError(
            f"Astolfi eigenvalues {eig.tolist()}: all must have negative real part"
        )
    target = P.polyfromroots(eig)
    if np.max(np.abs(target.imag)) > 1e-9 * np.max(np.abs(target)):
        raise ControllerSetupError("Astolfi eigenvalues: complex values must come in pairs")
    target = target.real

    def tail(j: int) -> np.ndarray:  # prod_{r=j+1}^{n-2} (λ - r k), low-to-high coefficients
        out = np.array([1.0])
        for r in range(j + 1, n - 1):
            out = P.polymul(out, [-r * k, 1.0])
        return out

    base = P.polymul([0.0, 1.0], tail(0))  # the p-free part: λ ∏ (λ - r k)
    columns = [-tail(0)] + [-((-k) ** j) * tail(j) for j in range(1, n - 1)]
    A = np.zeros((n - 1, n - 1))
    for i, col in enumerate(columns):
        A[: len(col), i] = col
    rhs = target[: n - 1] - base[: n - 1]
    return np.linalg.solve(A, rhs)


def default_deadband(n: int, *, scale: float = 1.0, xi_tol: float = 1e-6) -> float:
    """The band |x1| ≤ δ on which u = 0 (see module doc)."""
    return (EPS * scale / xi_tol) ** (1.0 / (n - 2))


@dataclass(frozen=True)
class AstolfiLaw:
    """Astolfi's law in chained coordinates.

    Args:
        n: Number of chained states.
        k: Gain of u1 = -k x1 [1/s].
        p: Gains p2..pn (see :func:`place_poles`).
        x1_deadband: |x1| at or below which u = 0 (default :func:`default_deadband`).
    """

    n: int
    k: float
    p: tuple[float, ...]
    x1_deadband: float = field(default=-1.0)

    def __post_init__(self) -> None:
        if len(self.p) != self.n - 1:
            raise ControllerSetupError(f"Astolfi: need {self.n - 1} gains p, got {len(self.p)}")
        if self.x1_deadband < 0:
            object.__setattr__(self, "x1_deadband", default_deadband(self.n))

    @classmethod
    def from_poles(
        cls, n: int, k: float, eigenvalues: Vec | None = None, *, x1_deadband: float | None = None
    ) -> AstolfiLaw:
        p = tuple(float(v) for v in place_poles(n, k, eigenvalues))
        return cls(n, k, p, -1.0 if x1_deadband is None else x1_deadband)

    def inputs(self, x: Vec) -> tuple[float, float]:
        x1 = x[0]
        if abs(x1) <= self.x1_deadband:
            return 0.0, 0.0
        u2 = 0.0
        inv = 1.0
        for i, pi in enumerate(self.p):  # i = 0 -> p2 x2
            u2 += pi * x[i + 1] * inv
            inv /= x1
        return -self.k * x1, u2

    def inputs_dot(self, x: Vec, xdot: Vec) -> tuple[float, float]:
        x1, x1d = x[0], xdot[0]
        if abs(x1) <= self.x1_deadband:
            return 0.0, 0.0
        u2d = 0.0
        for i, pi in enumerate(self.p):  # term p x_{i+2} / x1^i
            u2d += pi * (xdot[i + 1] / x1**i - i * x[i + 1] * x1d / x1 ** (i + 1))
        return -self.k * x1d, u2d


@dataclass(frozen=True)
class Astolfi:
    """Astolfi's feedback for one part through its chained chart.

    Args:
        chart: The part's chained chart (its target is x = 0).
        law: The law in chained coordinates; ``law.n`` must equal ``chart.n``.
    """

    chart: ChainedChart
    law: AstolfiLaw

    def __post_init__(self) -> None:
        if self.law.n != self.chart.n:
            raise ControllerSetupError(
                f"Astolfi law has n = {self.law.n} but the chart has n = {self.chart.n}"
            )

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        w = self.law.inputs(self.chart.to_chained(q))
        return self.chart.zeta_from_inputs(q, w)

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        x = self.chart.to_chained(q)
        w = self.law.inputs(x)
        zr = self.chart.zeta_from_inputs(q, w)
        za = zr if zeta is None else zeta
        xdot = chained_rhs(x, self.chart.inputs_from_zeta(q, za))
        wdot = self.law.inputs_dot(x, xdot)
        zrd = self.chart.zeta_from_inputs_dot(q, self.chart.qdot(q, za), w, wdot)
        return zr, zrd
