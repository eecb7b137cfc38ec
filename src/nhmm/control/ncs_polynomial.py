r"""Nakamura–Chung–Sørdalen polynomial steering, open loop (paper eqs. 18–19).

For an n-state chained system steered from x(0) to x(T) = 0 (the part's
target, in the chart's shifted coordinates):

.. math:: w_1 = b_0 = \frac{x_1(T) - x_1(0)}{T},\qquad
          w_2 = c_0 + c_1 t + \dots + c_{n-2} t^{n-2},

and integrating the chained system gives x(T) = N x(0) + M c, linear in
c. We build M and N by integrating polynomials exactly (numpy.polynomial)
rather than from a printed table; for n = 4 they equal the paper's eq. 19
except for one entry: N[3,2] (the coefficient of z3(0) in z4(T)) is
b0·T, not the printed b0²·T (integrate ż4 = z3 b0 once: z4 gains b0 T z3(0)).

The law is open loop: ζr(t) is computed along the *nominal* trajectory
x_nom(t) (a polynomial in t), mapped to the configuration by the chart's
inverse; the measured state is not used. After T the reference is ζr = 0.
M is singular when x1(0) = x1(T) (b0 = 0): refused with a clear error.

Timing. With ``timing = "constant"`` (the paper's) w1 = b0 over [0, T), so ζr
jumps from the plan's last value to 0 at T (and starts at a non-zero value):
on a dynamic plant the jump kicks the torque. ``timing = "smooth"`` traces
the same path on the clock s(t) = T σ(t/T), σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵: the
chained system is driftless, so x(t) = x̃(s(t)) is a solution for the inputs

.. math:: w(t) = \dot s\, \tilde w(s(t)),\qquad
          \dot w(t) = \ddot s\, \tilde w(s) + \dot s^2\, \tilde w'(s),

with x̃, w̃ the constant-timing plan. ṡ = σ'(τ) and s̈ = σ''(τ)/T vanish at
both ends, so ζr and ζ̇r start and end at 0 continuously (no kick); the
inputs peak at σ'(1/2) = 15/8 of the constant-timing ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Literal, get_args

import numpy as np
from numpy.polynomial import Polynomial
from pydantic import Field

from nhmm.config_types import LawConfig, Rng, StrictNum
from nhmm.control.base import PartController
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import ChainedChart, Vec

Timing = Literal["constant", "smooth"]
"""The plan's clock: the paper's constant w1, or the same path on a quintic clock."""
TIMINGS = get_args(Timing)
"""Clocks of the plan: the paper's constant w1, or the same path on a quintic clock."""


def chained_polynomials(x0: Vec, b0: float, c: Vec) -> list[Polynomial]:
    """x_i(t) as polynomials in t under w1 = b0, w2 = Σ c_j t^j, from x(0) = x0."""
    n = len(x0)
    polys = [Polynomial([x0[0], b0]), Polynomial([x0[1]]) + Polynomial(list(c)).integ()]
    for i in range(2, n):
        polys.append(Polynomial([x0[i]]) + (b0 * polys[i - 1]).integ())
    return polys


def steering_matrices(n: int, b0: float, T: float) -> tuple[np.ndarray, np.ndarray]:
    """M, N of eq. 19 for n states: (x2..xn)(T) = M c + N (x2..xn)(0), shapes (n-1, n-1)."""
    m = n - 1
    M = np.zeros((m, m))
    N = np.zeros((m, m))
    zeros = [0.0] * m
    for j in range(m):
        c = zeros.copy()
        c[j] = 1.0
        M[:, j] = [p(T) for p in chained_polynomials([0.0] * n, b0, c)[1:]]
        x0 = [0.0] * n
        x0[j + 1] = 1.0
        N[:, j] = [p(T) for p in chained_polynomials(x0, b0, zeros)[1:]]
    return M, N


def quintic(tau: float, scale: float = 1.0) -> tuple[float, float, float]:
    """scale·σ(τ), σ'(τ), σ''(τ) of the quintic clock σ = 10τ³ − 15τ⁴ + 6τ⁵: 0 → 1 on
    [0, 1], at rest (σ' = σ'' = 0) at both ends. The smooth plans (scale = T: the clock in
    seconds), the correcting plans' segments and the hybrid's brake all run on it.
    """
    t2 = tau * tau
    return (
        scale * t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - tau) ** 2,
        60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
    )


@dataclass(frozen=True)
class NCSPolynomial(PartController):
    """Open-loop polynomial steering of one part from q0 to the chart's target in time T.

    Args:
        chart: The part's chained chart.
        q0: Initial part configuration (the plan starts here).
        T: Horizon [s], > 0.
        timing: ``"constant"`` (the paper's w1 = b0) or ``"smooth"`` (the same path on a
            quintic clock; ζr starts and ends at 0, see the module doc).
    """

    chart: ChainedChart
    q0: tuple[float, ...]
    T: float
    timing: str = "constant"
    b0: float = field(init=False)
    c: tuple[float, ...] = field(init=False)
    _coef: tuple[tuple[float, ...], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.T > 0):
            raise ControllerSetupError(f"NCS polynomial horizon T = {self.T!r}: must be > 0")
        if self.timing not in TIMINGS:
            raise ControllerSetupError(
                f"NCS polynomial timing {self.timing!r}: allowed are {list(TIMINGS)}"
            )
        x0 = self.chart.to_chained(self.q0)
        n = self.chart.n
        b0 = -x0[0] / self.T
        if b0 == 0.0:
            raise ControllerSetupError(
                "NCS polynomial: z1(0) = z1(T) (the first chained coordinate does not move), "
                "so M of eq. 19 is singular; choose a target whose first chained coordinate "
                "differs from the start (for the arm: phi_target != phi_start)"
            )
        M, N = steering_matrices(n, b0, self.T)
        cond = np.linalg.cond(M)
        if not np.isfinite(cond) or cond > 1e12:
            raise ControllerSetupError(
                f"NCS polynomial: M of eq. 19 is ill-conditioned (cond = {cond:.3g}); "
                "increase |z1(T) - z1(0)| or change T"
            )
        c = np.linalg.solve(M, -N @ np.asarray(x0[1:]))
        object.__setattr__(self, "b0", float(b0))
        object.__setattr__(self, "c", tuple(float(v) for v in c))
        polys = chained_polynomials(x0, b0, self.c)
        object.__setattr__(self, "_coef", tuple(tuple(float(a) for a in p.coef) for p in polys))

    def compiled(self) -> tuple[int, np.ndarray] | None:
        """The law's number and numbers for :mod:`nhmm.control.kernels` (the arm's plan;
        None for another chart).
        """
        if type(self) is not NCSPolynomial:  # a subclass may change the law: it is not compiled
            return None
        from nhmm.control.law_numbers import NCS_ARM
        from nhmm.kinematics.ncs_arm import ArmChart

        chart = self.chart
        if not isinstance(chart, ArmChart):
            return None
        p = [self.T, float(self.timing != "constant"), self.b0, chart.ratios.a2, chart.ratios.a3]
        p += [*chart.z_target, len(self.c), *self.c]
        for coef in self._coef:
            p += [len(coef), *coef]
        return NCS_ARM, np.array(p, dtype=float)

    def clock(self, t: float) -> tuple[float, float, float]:
        """(s, ṡ, s̈) of the plan's clock at t: s = t for constant timing (clamped to [0, T])."""
        if self.timing == "constant":
            return min(max(t, 0.0), self.T), 1.0, 0.0
        s, sd, sdd = quintic(min(max(t / self.T, 0.0), 1.0), self.T)
        return s, sd, sdd / self.T

    def nominal_chained(self, t: float) -> list[float]:
        """Planned chained state x_nom(t) (held at the target after T)."""
        tt = self.clock(t)[0]
        out = []
        for coef in self._coef:  # Horner
            acc = 0.0
            for a in reversed(coef):
                acc = acc * tt + a
            out.append(acc)
        return out

    def inputs(self, t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """Planned chained inputs w(t) and ẇ(t)."""
        if not (0.0 <= t < self.T):
            return (0.0, 0.0), (0.0, 0.0)
        s, sd, sdd = self.clock(t)
        w2 = 0.0
        w2d = 0.0  # d w̃2 / ds
        tp = 1.0
        for j, cj in enumerate(self.c):
            w2 += cj * tp
            if j + 1 < len(self.c):
                w2d += (j + 1) * self.c[j + 1] * tp
            tp *= s
        if self.timing == "constant":
            return (self.b0, w2), (0.0, w2d)
        return (sd * self.b0, sd * w2), (sdd * self.b0, sdd * w2 + sd * sd * w2d)

    def nominal_q(self, t: float) -> list[float]:
        """Planned part configuration q_nom(t)."""
        return self.chart.from_chained(self.nominal_chained(t))

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The plan's ζr at time t (open loop: on the nominal path, q unused)."""
        (w, _) = self.inputs(t)
        return self.chart.zeta_from_inputs(self.nominal_q(t), w)

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the plan at time t (open loop)."""
        w, wdot = self.inputs(t)
        qn = self.nominal_q(t)
        zr = self.chart.zeta_from_inputs(qn, w)
        zrd = self.chart.zeta_from_inputs_dot(qn, self.chart.qdot(qn, zr), w, wdot)
        return zr, zrd


class NCSPolynomialConfig(LawConfig):
    """The ``ncs_polynomial`` law's keys (scenario table ``[arm.controller]``)."""

    kind: Literal["ncs_polynomial"]
    T: Annotated[StrictNum, Rng(1e-3, 1e4)] = Field(description="horizon [s]")
    timing: Timing = Field(
        default="constant",
        description="the paper's constant w1 (ζr jumps to 0 at T), or the same path on a "
        "quintic clock (ζr starts and ends at 0)",
    )


@law("ncs_polynomial", part="both", config=NCSPolynomialConfig)
def build_ncs_polynomial(cfg: NCSPolynomialConfig, setup: PartSetup) -> PartController:
    """Open-loop polynomial steering (eqs. 17–19) from the start to the target in T."""
    return NCSPolynomial(setup.chart, tuple(setup.start), cfg.T, cfg.timing)
