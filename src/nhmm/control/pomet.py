r"""A smooth (C^∞) time-varying stabilizer of the 3-state chained system (the platform).

Source: the Pomet-type smooth law (J.-B. Pomet, "Explicit design of time-varying
stabilizing control laws for a class of controllable systems without drift", Systems &
Control Letters 18:147–158, 1992) that M'Closkey & Murray (IEEE TAC 42(5), 1997) take as
the smooth starting point of their homogeneous design. The stored literature holds only
abstracts; the law below, its signs and its rate are derived here for the paper's ordering
(ẋ1 = u1, ẋ2 = u2, ẋ3 = x2 u1) and tested in ``tests/test_pomet.py``.

.. math:: u_1 = -k\,(x_1 - x_3\cos\omega t),\qquad u_2 = -k\,(x_2 - x_3^2 \sin\omega t).

Unlike :mod:`nhmm.control.samson` (Lipschitz where u1 = 0) every term is a polynomial in x
times a trigonometric function of t, so u and its derivatives are smooth everywhere.

Rate (first-order averaging, derived). For small x3, x1 and x2 follow their filtered
excitations, x1 = k x3 (k cos ωt + ω sin ωt)/(k² + ω²) and
x2 = k x3² (k sin ωt − ω cos ωt)/(k² + ω²), so u1 = k ω x3 (ω cos ωt − k sin ωt)/(k² + ω²)
and ẋ3 = x2 u1 averages to

.. math:: \dot x_3 = -\gamma x_3^3,\qquad \gamma = \frac{k^2\omega}{2(k^2+\omega^2)},\qquad
          x_3(t) \approx \frac{1}{\sqrt{x_3(0)^{-2} + 2\gamma t}} \sim \frac{1}{\sqrt{2\gamma t}}

(the sign of the x3² term decides between −γ and +γ: with the opposite sign the average
drives x3 away). Polynomial, not exponential, as for every Lipschitz stabilizer of a
chained system; x1 = O(x3) and x2 = O(x3²) follow.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from nhmm.compiled import jitable
from nhmm.config_types import LawConfig
from nhmm.control import law_numbers
from nhmm.control.kernel_law import KernelLaw
from nhmm.control.registry import PartSetup, law
from nhmm.control.samson import Gain
from nhmm.errors import ControllerSetupError


class PometConfig(LawConfig):
    """Keys of :class:`PometLaw` (``kind = "pomet"``).

    Attributes:
        k: Gain [1/s] of both filters; allowed (0, 1e6].
        omega: Frequency ω of the excitation [rad/s]; allowed (0, 1e6]. γ = k² ω / 2(k² + ω²)
            is largest at ω = k for a given k (γ = k/4).
    """

    kind: Literal["pomet"] = "pomet"
    k: Gain = Field(default=1.0, description="gain of both filters [1/s]")
    omega: Gain = Field(default=1.0, description="frequency ω of the excitation [rad/s]")

    @property
    def gamma(self) -> float:
        """γ of the averaged ẋ3 = −γ x3³ (module doc)."""
        return self.k**2 * self.omega / (2 * (self.k**2 + self.omega**2))


@jitable
def pomet_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """(u1, u2) at time t [s] and chained state x (module doc); ``p[p[2]:]`` = (k, ω)."""
    o = int(p[2])
    k, om = p[o], p[o + 1]
    return (
        -k * (x[0] - x[2] * math.cos(om * t)),
        -k * (x[1] - x[2] ** 2 * math.sin(om * t)),
    )


@jitable
def pomet_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt of :func:`pomet_u` along ẋ = ``xd`` (exact, everywhere)."""
    o = int(p[2])
    k, om = p[o], p[o + 1]
    c, s = math.cos(om * t), math.sin(om * t)
    du1 = -k * (xd[0] - xd[2] * c + x[2] * om * s)
    du2 = -k * (xd[1] - 2 * x[2] * xd[2] * s - x[2] ** 2 * om * c)
    return du1, du2


class PometLaw(KernelLaw):
    """The smooth time-varying law for n = 3 (module doc); its step is :func:`pomet_u`,
    :func:`pomet_du`.

    Args:
        n: Number of chained states; must be 3 (the platform).
        config: Gains.
    """

    kernel_kind: ClassVar[int] = law_numbers.POMET

    def __init__(self, n: int = 3, config: PometConfig | None = None) -> None:
        if n != 3:
            raise ControllerSetupError(f"pomet: n = {n!r}: allowed only n = 3 (the platform)")
        self.n = n
        self.config = config or PometConfig()

    def kernel_numbers(self) -> list[float]:
        """(k, ω) of :func:`pomet_u`."""
        return [self.config.k, self.config.omega]


@law("pomet", part="platform", config=PometConfig)
def build_pomet(cfg: PometConfig, setup: PartSetup) -> PometLaw:
    """Pomet-type C^∞ time-varying feedback for the platform (rate 1/sqrt(t))."""
    return PometLaw(setup.chart.n, cfg)
