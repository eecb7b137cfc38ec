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
below ξ_tol. The gains then amplify that noise into u2: ε s Σ_{i≥3} |p_i| /
|x1|^(i-2), which for slow k (large p: k = 0.25 has p4 = −250) pushes x2 off
by 3e-5 while x1 crosses the last decade before the band. So δ is also at
least the band outside which that noise stays below u_tol = 1e-4 (each term
at most u_tol/(n−2)). For the arm (n = 4) δ = 1.7e-5 at k = 1 (2.2e-5 at
k = 0.5, 3.3e-5 at k = 0.25); for the platform (n = 3) δ ≈ 2.2e-10. Inside
the band the kinematic system stands still (u = 0), so the state error left
is the one at entry: **the floor**. x1 itself is left at δ, which for the
arm moves θ2, θ3 by about 0.18 δ ≈ 3e-6 rad (the bundled 7.1 run ends at
3.0e-6 rad); the platform's floor is δ ≈ 2.2e-10 rad of heading. Rounding of
the absolute coordinates (ε s) sets it: a smaller band would let noise, not
the law, steer. Measured on the kinematic plant (``tests/test_astolfi.py``):
k = 0.25 … 4 end within 6e-6 rad (arm) and 1e-11 m (platform).

Restarts (:class:`nhmm.control.astolfi_restarts.RestartingAstolfi`). The band is entered after
t_δ = ln(|x1(0)|/δ)/k; if k is fast against Λ (k = 4 with Λ at −2: t_δ ≈ 2.8 s
for the arm), ξ has not converged by then and the state freezes far from the
target (the platform 4.4e-4 m off, the arm 71° in θ1). The theorem's own
recipe for x1(0) = 0 applies: move x1 out of the band with u = (±c, 0), then
apply the law again. While u2 = 0 the chained system only shears
(ẋ_{i+1} = x_i u1): x2 stays, and x3..xn change by terms of the size of what
is left times the move. The restarted
law's k_r is chosen so that ξ converges before x1 is back in the band: on the
kinematic closed loop ξ(t) = exp(Λ(k_r) t) ξ(0) exactly, so the largest
k_r ∈ {k·0.8^j} whose predicted state at t_δ(k_r) is within δ/10 of the
target is taken. A restart happens when x1 enters the band with
max_{i≥2} |x_i| > δ (more than the band itself leaves); at most ``restarts`` times.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.polynomial import polynomial as P

from nhmm.compiled import jitable
from nhmm.control import law_numbers
from nhmm.control.kernel_part import KernelPart
from nhmm.errors import ControllerSetupError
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


U_TOL = 1e-4
"""Budget for the rounding noise the gains carry into u2 outside the band (see module doc)."""


def default_deadband(
    n: int,
    p: Vec | None = None,
    *,
    scale: float = 1.0,
    xi_tol: float = 1e-6,
    u_tol: float = U_TOL,
) -> float:
    r"""The band |x1| ≤ δ on which u = 0 (see module doc).

    δ = max((ε s/ξ_tol)^(1/(n−2)), max_i (ε s (n−2) |p_i| / u_tol)^(1/(i−2))), the second
    over i = 3..n (p given): outside it every ξ_i carries noise below ξ_tol and u2 below
    u_tol.
    """
    delta = (EPS * scale / xi_tol) ** (1.0 / (n - 2))
    if p is not None:
        for i in range(3, n + 1):  # p[i - 2] multiplies x_i / x1^(i-2)
            term = (EPS * scale * (n - 2) * abs(p[i - 2]) / u_tol) ** (1.0 / (i - 2))
            delta = max(delta, term)
    return delta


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
            object.__setattr__(self, "x1_deadband", default_deadband(self.n, self.p))

    @classmethod
    def from_poles(
        cls, n: int, k: float, eigenvalues: Vec | None = None, *, x1_deadband: float | None = None
    ) -> AstolfiLaw:
        """The law for n states with the closed loop's ``eigenvalues`` (default −k·(1, 2, ...))."""
        p = tuple(float(v) for v in place_poles(n, k, eigenvalues))
        return cls(n, k, p, -1.0 if x1_deadband is None else x1_deadband)

    def inputs(self, x: Any) -> tuple[Any, Any]:
        """(u1, u2) at the chained state x, whose entries may be arrays: the kinematic batch
        (:mod:`nhmm.batch`) evaluates many states at once, which the scalar step of
        :func:`astolfi_u` does not.
        """
        x1 = x[0]
        if isinstance(x1, np.ndarray):
            live = np.abs(x1) > self.x1_deadband
            u1, u2 = self._outside_band(x, np.where(live, x1, 1.0))
            return np.where(live, u1, 0.0), np.where(live, u2, 0.0)
        if abs(x1) <= self.x1_deadband:
            return 0.0, 0.0
        return self._outside_band(x, x1)

    def _outside_band(self, x: Any, x1: Any) -> tuple[Any, Any]:
        u2 = 0.0
        inv = 1.0
        for i, pi in enumerate(self.p):  # i = 0 -> p2 x2
            u2 += pi * x[i + 1] * inv
            inv /= x1
        return -self.k * x1, u2


@jitable
def astolfi_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """Eq. 13-14's (u1, u2) at the chained state x; ``p[p[2]:]`` = (k, δ, p2..pn); u = 0
    on the band |x1| ≤ δ.
    """
    o = int(p[2])
    k, band = p[o], p[o + 1]
    x1 = x[0]
    if abs(x1) <= band:
        return 0.0, 0.0
    u2 = 0.0
    inv = 1.0
    for i in range(x.shape[0] - 1):  # i = 0 -> p2 x2
        u2 += p[o + 2 + i] * x[i + 1] * inv
        inv /= x1
    return -k * x1, u2


@jitable
def astolfi_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt of :func:`astolfi_u` along ẋ = ``xd`` (0 inside the band)."""
    o = int(p[2])
    k, band = p[o], p[o + 1]
    x1, x1d = x[0], xd[0]
    if abs(x1) <= band:
        return 0.0, 0.0
    u2d = 0.0
    for i in range(x.shape[0] - 1):  # term p x_{i+2} / x1^i
        u2d += p[o + 2 + i] * (xd[i + 1] / x1**i - i * x[i + 1] * x1d / x1 ** (i + 1))
    return -k * x1d, u2d


@dataclass(frozen=True)
class Astolfi(KernelPart):
    """Astolfi's feedback for one part through its chained chart; its step is
    :func:`astolfi_u` and :func:`astolfi_du` (:mod:`nhmm.control.law_kernels`).

    Args:
        chart: The part's chained chart (its target is x = 0).
        law: The law in chained coordinates; ``law.n`` must equal ``chart.n``.
    """

    time_invariant: ClassVar[bool] = True
    """ζr depends on q only (∂ζr/∂t = 0; the governor skips computing it)."""
    kernel_kind: ClassVar[int] = law_numbers.ASTOLFI
    """The law's number (:mod:`nhmm.control.law_numbers`)."""

    chart: ChainedChart
    law: AstolfiLaw

    def __post_init__(self) -> None:
        if self.law.n != self.chart.n:
            raise ControllerSetupError(
                f"Astolfi law has n = {self.law.n} but the chart has n = {self.chart.n}"
            )
        self.set_params(self.chart, [self.law.k, self.law.x1_deadband, *self.law.p])
