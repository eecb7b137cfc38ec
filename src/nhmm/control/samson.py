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
:meth:`SamsonLaw.du` is the derivative off that set (one-sided jump of size
2 Σ_even k_i |x_i u̇1| there, a null set of times).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, ClassVar, Literal, TypeAlias

import numpy as np
from pydantic import Field

from nhmm.config_types import LawConfig, StrictNum
from nhmm.control.protocol import ChainedLaw
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import Vec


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


def chain_feedback(
    x: np.ndarray, xdot: np.ndarray | None, u1: float, du1: float, k: np.ndarray, scale: np.ndarray
) -> tuple[float, float]:
    """u2 = −Σ k_i a_i(u1) x_i s_i and its rate, a_i = |u1| (i even) or u1 (i odd).

    Args:
        x: Chained state, shape (n,) (x[0] = x1).
        xdot: ẋ, shape (n,), or None (then the rate is 0).
        u1: The first input u1.
        du1: Its rate u̇1.
        k: k_2..k_n, shape (n−1,).
        scale: s_i for i = 2..n and their rates, shape (2, n−1) (Samson: ones and zeros).

    Returns:
        (u2, du2).
    """
    sgn = math.copysign(1.0, u1) if u1 != 0.0 else 0.0
    u2 = du2 = 0.0
    for j in range(1, x.size):  # x[j] is x_{j+1}: even i = j + 1 <=> odd j
        a, da = (abs(u1), sgn * du1) if j % 2 == 1 else (u1, du1)
        s, ds = scale[0, j - 1], scale[1, j - 1]
        u2 -= k[j - 1] * a * x[j] * s
        if xdot is not None:
            du2 -= k[j - 1] * (da * x[j] * s + a * xdot[j] * s + a * x[j] * ds)
    return u2, du2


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


class ChainLaw(ChainedLaw):
    """What the laws of u1 = −k1 x1 + excitation, u2 = chain feedback share: the gains; the
    hooks keep the protocol's defaults (a static time-varying feedback: nothing to plan, no
    re-planning, no jumps).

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
    """Samson's time-varying feedback in chained coordinates (module doc).

    Args:
        n: Number of chained states, >= 3.
        config: Gains.
    """

    def __init__(self, n: int, config: SamsonConfig | None = None) -> None:
        super().__init__(n, config or SamsonConfig())
        self._ones = np.vstack([np.ones(n - 1), np.zeros(n - 1)])

    def _u1(self, t: float, x: np.ndarray, xdot: np.ndarray | None) -> tuple[float, float]:
        c = self.config
        s2 = float(x[1:] @ x[1:])
        sn, cs = math.sin(c.omega * t), math.cos(c.omega * t)
        u1 = -c.k1 * x[0] + c.kh * s2 * sn
        if xdot is None:
            return u1, 0.0
        ds2 = 2.0 * float(x[1:] @ xdot[1:])
        return u1, -c.k1 * xdot[0] + c.kh * (ds2 * sn + s2 * c.omega * cs)

    def u(self, t: float, x: Vec) -> tuple[float, float]:
        """(u1, u2) at time t [s] and chained state x (relative to the target)."""
        xa = np.asarray(x, dtype=float)
        u1, _ = self._u1(t, xa, None)
        return u1, chain_feedback(xa, None, u1, 0.0, self.k, self._ones)[0]

    def du(self, t: float, x: Vec, xdot: Vec) -> tuple[float, float]:
        """d(u1, u2)/dt along ẋ (off u1 = 0; module doc)."""
        xa, xd = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
        u1, du1 = self._u1(t, xa, xd)
        return du1, chain_feedback(xa, xd, u1, du1, self.k, self._ones)[1]


@law("samson", part="both", config=SamsonConfig)
def build_samson(cfg: SamsonConfig, setup: PartSetup) -> SamsonLaw:
    """Samson's smooth time-varying feedback (asymptotic, polynomial rate, not exponential)."""
    return SamsonLaw(setup.chart.n, cfg)
