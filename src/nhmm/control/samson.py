r"""Samson's smooth time-varying point stabilizer for an n-state chained system.

Source: C. Samson, "Control of chained systems: application to path following and
time-varying point-stabilization of mobile robots", IEEE TAC 40(1):64–77, 1995 — the
structure u1 = −k1 x1 + h(y, t), h periodic in t and vanishing at y = 0, with u2 the
source's path-following law in which u1 (or |u1|) multiplies every term. The stored
literature holds only the paper's abstract; the equations below are derived here, in the
paper's ordering (ẋ1 = u1, ẋ2 = u2, ẋ_i = x_{i−1} u1; Samson numbers the chain the other
way round), and tested in ``tests/test_samson.py``.

.. math::
    u_1 = -k_1 x_1 + k_h \|y\|^2 \sin\omega t,\qquad
    u_2 = -\sum_{i\ \mathrm{even}} k_i\,|u_1|\,x_i \;-\; \sum_{i\ \mathrm{odd}} k_i\,u_1\,x_i,
    \qquad y = (x_2, \dots, x_n).

Derivation of u2. On the "distance" σ with dσ = |u1| dt and ε = sign u1, w_i = ε^{n−i} x_i
obeys dw_i/dσ = w_{i−1} (i ≥ 3) and dw_2/dσ = ε^{n−2} u2 / |u1|: a chain of n−1
integrators from w_2 down to w_n. u2 above makes dw_2/dσ = −Σ k_i w_i, so in σ the chain is
linear, time-invariant, with characteristic polynomial λ^{n−1} + k_2 λ^{n−2} + … + k_n,
whose roots are the ``poles`` (Hurwitz).

Rate (derived by averaging; why it is not exponential). Once y is small, x1 follows the
filtered excitation: u1 = S φ(t) + O(S²), S = k_h‖y‖², φ(t) = ω(ω sin ωt + k1 cos ωt) /
(k1² + ω²) (zero mean), and ẏ = S M(t) y with M periodic. On the slow clock dτ = S dt the
first-order average ⟨M⟩ moves x2 only (⟨φ⟩ = 0 kills every u1 term, ⟨|φ|⟩ ≠ 0 keeps the
|u1| ones, which all enter ẋ2): x3..xn move only through higher-order averages. For n = 3,
x2 is slaved to x3 (x2 = O(S) x3) and the third-order average gives ẋ3 = −γ S³ x3 with
γ = k2 k3 ⟨|φ|Φ²⟩ > 0 (Φ the zero-mean primitive of φ), so with ‖y‖ ≈ |x3|

.. math:: \|y(t)\| \sim (6\gamma k_h^3\, t)^{-1/6}:\qquad
          -\frac{d\ln\|y\|}{d\ln t} \to \frac16,\qquad -\frac{d\ln\|y\|}{dt} \to 0,

polynomial, as every smooth (Lipschitz) stabilizer of a chained system must be (the
linearization at 0 is not controllable; M'Closkey & Murray 1997). Measured
(``tests/test_samson.py``): the exponent per doubling of t rises to 0.161–0.165 by
t = 6400 s. For n = 4 the exponent is still rising at t = 6400 s (0.09–0.15); we claim
no value. For n = 3, V = k3 x3² + x2² is a Lyapunov function: V̇ = −2 k2 |u1| x2² ≤ 0.

Smoothness. u is smooth in (t, x) except where u1 = 0, where |u1| makes u2 only Lipschitz;
:func:`samson_du` is the derivative off that set (one-sided jump of size
2 Σ_even k_i |x_i u̇1| there, a null set of times).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, ClassVar, Literal, TypeAlias

import numpy as np
from pydantic import Field

from nhmm.compiled import jitable
from nhmm.config_types import LawConfig, StrictNum
from nhmm.control import law_numbers
from nhmm.control.kernel_law import KernelLaw
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError


def chain_gains(n: int, poles: Sequence[float], key: str, scale: float = 1.0) -> np.ndarray:
    """k_2..k_n from the poles of λ^{n−1} + k_2 λ^{n−2} + … + k_n (default −s, −2s, …,
    −(n−1)s, s = ``scale``).

    Returns:
        k, shape (n−1,), k[0] = k_2.
    """
    if not poles:
        poles = tuple(-scale * j for j in range(1, n))
    if len(poles) != n - 1 or not all(
        isinstance(p, int | float) and math.isfinite(p) and p < 0 for p in poles
    ):
        raise ControllerSetupError(
            f"{key} = {list(poles)!r}: allowed {n - 1} finite negative numbers for n = {n}"
        )
    return np.poly(np.asarray(poles, dtype=float))[1:]


@jitable
def chain_feedback(
    p: np.ndarray,
    o: int,
    x: np.ndarray,
    xd: np.ndarray,
    u1: float,
    du1: float,
    rho: float,
    g: float,
) -> tuple:
    """u2 = −Σ k_i a_i(u1) x_i ρ^{−r_i} and its rate along ẋ = ``xd``, a_i = |u1| (i even)
    or u1 (i odd), r_i = i − 1 (Samson: ρ = 1, ρ̇ = 0).

    Args:
        p: The law's array; k_2..k_n at ``p[o:]``.
        o: Where k_2 is.
        x: Chained state, shape (n,) (x[0] = x1).
        xd: ẋ, shape (n,).
        u1: The first input u1.
        du1: Its rate u̇1.
        rho: ρ, dividing x_i by ρ^{i−1}.
        g: ρ̇ along ẋ.

    Returns:
        (u2, du2).
    """
    sgn = math.copysign(1.0, u1) if u1 != 0.0 else 0.0
    u2 = du2 = 0.0
    for j in range(1, x.shape[0]):  # x[j] is x_{j+1}: even i = j + 1 <=> odd j
        if j % 2 == 1:
            a, da = abs(u1), sgn * du1
        else:
            a, da = u1, du1
        s = rho ** -float(j)
        ds = -j * s / rho * g
        k = p[o + j - 1]
        u2 -= k * a * x[j] * s
        du2 -= k * (da * x[j] * s + a * xd[j] * s + a * x[j] * ds)
    return u2, du2


@jitable
def chain_inputs(p: np.ndarray, o: int, x: np.ndarray, u1: float, rho: float) -> float:
    """u2 of :func:`chain_feedback` alone (its lines for u2: the same number)."""
    u2 = 0.0
    for j in range(1, x.shape[0]):
        a = abs(u1) if j % 2 == 1 else u1
        u2 -= p[o + j - 1] * a * x[j] * rho ** -float(j)
    return u2


@jitable
def samson_eval(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """(u1, u2, u̇1, u̇2) of Samson's law (module doc) along ẋ = ``xd``;
    ``p[p[2]:]`` = (k1, kh, ω, k_2..k_n).
    """
    o = int(p[2])
    k1, kh, om = p[o], p[o + 1], p[o + 2]
    s2 = ds2 = 0.0
    for i in range(1, x.shape[0]):
        s2 += x[i] * x[i]
        ds2 += x[i] * xd[i]
    sn, cs = math.sin(om * t), math.cos(om * t)
    u1 = -k1 * x[0] + kh * s2 * sn
    du1 = -k1 * xd[0] + kh * (2.0 * ds2 * sn + s2 * om * cs)
    u2, du2 = chain_feedback(p, o + 3, x, xd, u1, du1, 1.0, 0.0)
    return u1, u2, du1, du2


@jitable
def samson_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """Samson's (u1, u2) at time t [s] and chained state x (:func:`samson_eval`)."""
    u1, u2, _, _ = samson_eval(p, t, x, x)
    return u1, u2


@jitable
def samson_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt of Samson's law along ẋ = ``xd`` (off u1 = 0; module doc)."""
    _, _, du1, du2 = samson_eval(p, t, x, xd)
    return du1, du2


Gain: TypeAlias = Annotated[StrictNum, Field(gt=0.0, le=1e6)]
"""A gain: a finite number in (0, 1e6]."""
Poles: TypeAlias = Annotated[
    list[Annotated[StrictNum, Field(lt=0.0, ge=-1e3)]], Field(max_length=8)
]
"""Poles: up to 8 finite numbers in [-1e3, 0); a list in a scenario file."""


class SamsonConfig(LawConfig):
    """Keys of :class:`SamsonLaw` (``kind = "samson"``; with other defaults, the base of
    the homogeneous law's).

    Attributes:
        k1: Gain on x1 in u1 [1/s]; allowed (0, 1e6].
        kh: Amplitude gain of the excitation h = kh ‖y‖² sin ωt; allowed (0, 1e6].
        omega: Frequency ω of h [rad/s]; allowed (0, 1e6].
        poles: The n−1 roots of the σ-chain's characteristic polynomial, all < 0; empty for
            the default (−1, −2, …, −(n−1) here). The count is checked when the law is
            built for its part (n − 1: 2 for the platform, 3 for the arm).
    """

    key: ClassVar[str] = "samson"
    """The law's name in error messages."""
    pole_scale: ClassVar[float] = 1.0
    """s of the default poles −s, −2s, …"""

    kind: Literal["samson"] = "samson"
    k1: Gain = Field(default=1.0, description="gain on x1 in u1 = -k1 x1 + h [1/s]")
    kh: Gain = Field(default=1.0, description="amplitude gain of h = kh |y|^2 sin(ωt)")
    omega: Gain = Field(default=1.0, description="frequency ω of the excitation [rad/s]")
    poles: Poles = Field(
        default_factory=list,
        description="the n-1 roots of the σ-chain's polynomial, all < 0; [] = -1, -2, ..",
    )


class ChainLaw(KernelLaw):
    """What the laws of u1 = −k1 x1 + excitation, u2 = chain feedback share: the gains; the
    hooks keep the protocol's defaults (a static time-varying feedback: nothing to plan, no
    re-planning, no jumps). Their step is compiled (:class:`~nhmm.control.kernel_law.KernelLaw`).

    Args:
        n: Number of chained states, >= 3.
        config: Gains.
    """

    def __init__(self, n: int, config: SamsonConfig) -> None:
        if not (isinstance(n, int) and n >= 3):
            raise ControllerSetupError(f"{config.key}: n = {n!r}: allowed an integer >= 3")
        self.n = n
        self.config = config
        self.k = chain_gains(n, config.poles, f"{config.key}.poles", config.pole_scale)


class SamsonLaw(ChainLaw):
    """Samson's time-varying feedback in chained coordinates (module doc); its step is
    :func:`samson_u`, :func:`samson_du`.

    Args:
        n: Number of chained states, >= 3.
        config: Gains.
    """

    kernel_kind: ClassVar[int] = law_numbers.SAMSON

    def __init__(self, n: int, config: SamsonConfig | None = None) -> None:
        super().__init__(n, config or SamsonConfig())

    def kernel_numbers(self) -> list[float]:
        """(k1, kh, ω, k_2..k_n) of :func:`samson_eval`."""
        c = self.config
        return [c.k1, c.kh, c.omega, *self.k]


@law("samson", part="both", config=SamsonConfig)
def build_samson(cfg: SamsonConfig, setup: PartSetup) -> SamsonLaw:
    """Samson's smooth time-varying feedback (asymptotic, polynomial rate, not exponential)."""
    return SamsonLaw(setup.chart.n, cfg)
