"""Astolfi's law with restarts: it reaches the target for every gain it accepts; the
``astolfi`` kind of the scenario files (``restarts = 0``: the paper's law).

See the "Restarts" paragraph of :mod:`nhmm.control.astolfi` for the why and
the recipe (the theorem's own for x1(0) = 0): when x1 reaches the band before
ξ has converged, move x1 out with u = (±c, 0) and restart the law with the
fastest k_r whose exact ξ-prediction converges before the band.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, StrictInt, model_validator

from nhmm.compiled import jitable
from nhmm.config_types import LawConfig, Rng, StrictNum
from nhmm.control import law_numbers
from nhmm.control.astolfi import Astolfi, AstolfiLaw, astolfi_du, astolfi_u, lambda_matrix
from nhmm.control.base import PartController
from nhmm.control.kernel_part import KernelPart
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import ChainedChart, Vec
from nhmm.kinematics.chart_kernels import to_chained

RESTART_RATIO = 0.8
"""Restarted laws try k_r = k·0.8^j, j = 1, 2, ... (see module doc)."""
CHECK_EVERY_S = 0.005
"""How often [s of simulated time] :meth:`RestartingAstolfi.at_step` looks at the state."""
RESTART_STEPS = 40
"""How many of those k_r are tried (down to k·0.8^40 ≈ 1.3e-4 k)."""
SAMPLED_FLOOR = 1e-6
"""Default ``floor`` on the mujoco plant [chart units]. There the closed loop holds the
platform at about 2e-8 m from its target (measured on ``paper_7_2_platform_astolfi``,
x2 ≈ 2e-8 from 15 s on while x1 goes on converging), and that floor, not the gains, is
what a restart would then see: it would turn the platform 0.5 rad and spend seconds to
act on an error 1000× below the run's reach tolerance (1e-3). 1e-6 is 50× that floor."""


# the state after the active law's numbers (k, δ, p2..pn) in p, from o + n + 1
_LAW_K, _RESTARTS, _FLOOR, _X1, _STARTED, _MOVE, _DONE, _NEXT = range(8)


@jitable
def _state(p: np.ndarray, n: int) -> int:
    """Where the restarting law's state begins in ``p`` (after k, δ, p2..pn)."""
    return int(p[2]) + n + 1


@jitable
def restarting_u(p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """(u1, u2): the move out of the band, u = (±k |restart_x1|, 0), or the active law."""
    a = _state(p, x.shape[0])
    if p[a + _MOVE] != 0.0:
        return p[a + _MOVE] * p[a + _LAW_K], 0.0
    return astolfi_u(p, t, x)


@jitable
def restarting_du(p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """d(u1, u2)/dt: 0 while moving (constant inputs), else the active law's."""
    if p[_state(p, x.shape[0]) + _MOVE] != 0.0:
        return 0.0, 0.0
    return astolfi_du(p, t, x, xd)


@jitable
def restarting_at_step(p: np.ndarray, t: float, x: np.ndarray) -> int:
    """:meth:`RestartingAstolfi.at_step`'s switch: every :data:`CHECK_EVERY_S`, start a move
    out of the band (CHANGED), or at its end ask for the restarted law (PLAN: a pole
    placement and a matrix exponential, made in Python by :meth:`RestartingAstolfi.plan`).
    """
    a = _state(p, x.shape[0])
    if p[a + _STARTED] != 0.0 and t < p[a + _NEXT]:
        return 0
    move = p[a + _MOVE]
    if move != 0.0 and x[0] * move >= move * move:  # out at |x1| >= |restart_x1|
        return 2  # plan() sets the next check, the restarted law, and ends the move
    p[a + _NEXT] = t + CHECK_EVERY_S
    if p[a + _STARTED] == 0.0:
        p[a + _STARTED] = 1.0
        if math.isnan(p[a + _X1]):
            mag = min(max(abs(x[0]), 0.1), 1.0)
            p[a + _X1] = mag if x[0] >= 0 else -mag
    if move != 0.0:
        return 0
    band = p[int(p[2]) + 1]
    big = 0.0
    for i in range(1, x.shape[0]):
        big = max(big, abs(x[i]))
    if abs(x[0]) <= band and p[a + _DONE] < p[a + _RESTARTS] and big > max(band, p[a + _FLOOR]):
        p[a + _DONE] += 1.0
        p[a + _MOVE] = p[a + _X1]
        return 1
    return 0


@jitable
def restarting_time_to_jump(p: np.ndarray, t: float, x: np.ndarray) -> float:
    """Clock time [s] from t to the check at which the mode changes, for the governor: a
    move out of the band starts (x1 reaches the band as x1 e^{−k t}, while ξ is not within
    it) or ends (x1 moves at ±k |restart_x1|); inf when no restart is due.
    """
    a, o = _state(p, x.shape[0]), int(p[2])
    if p[a + _STARTED] == 0.0:
        return math.inf
    move = p[a + _MOVE]
    if move != 0.0:
        rate = abs(move) * p[a + _LAW_K]
        sigma = max(abs(move) - x[0] * math.copysign(1.0, move), 0.0) / rate
    else:
        band = p[o + 1]
        big = 0.0
        for i in range(1, x.shape[0]):
            big = max(big, abs(x[i]))
        if p[a + _DONE] >= p[a + _RESTARTS] or big <= max(band, p[a + _FLOOR]):
            return math.inf
        ax1 = abs(x[0])
        sigma = math.log(ax1 / band) / p[o] if ax1 > band else 0.0
    if math.isinf(sigma):  # a band of 0: x1 never reaches it
        return math.inf
    # the mode changes at the first check at or after t + sigma
    at, next_check = t + sigma, p[a + _NEXT]
    n = max(math.ceil((at - next_check) / CHECK_EVERY_S - 1e-9), 0)
    return next_check + n * CHECK_EVERY_S - t


@dataclass
class RestartingAstolfi(KernelPart):
    """Astolfi's law that restarts when x1 reaches its band before ξ has converged.

    See the module doc. The mode (law or move) changes only in :meth:`at_step`, which
    the run loop calls with the measured part configuration before each step, so
    between steps ζr is a pure function of (t, q) as for :class:`Astolfi`. Its step is
    :func:`restarting_u`, :func:`restarting_du` and :func:`restarting_at_step`
    (:mod:`nhmm.control.law_kernels`); its mode and the law in force live in :attr:`p`.

    Args:
        chart: The part's chained chart.
        law: The law in chained coordinates (the scenario's k and Λ).
        restarts: How many restarts at most (0: the paper's law with its band).
        restart_x1: |x1| to move out to before a restart [chart unit of x1]; default
            |x1(0)| clipped to [0.1, 1].
        eigenvalues: Λ's spectrum, kept by the restarted laws (None: the default).
        floor: No restart while max |x2..xn| <= floor (0: whenever ξ is outside the band;
            :data:`SAMPLED_FLOOR` on the mujoco plant).
    """

    time_invariant: ClassVar[bool] = True
    """ζr depends on q only (∂ζr/∂t = 0; the governor skips computing it)."""
    kernel_kind: ClassVar[int] = law_numbers.ASTOLFI_RESTARTS
    """The law's number (:mod:`nhmm.control.law_numbers`)."""
    kernel_replans: ClassVar[bool] = True
    """The mode switches in :func:`restarting_at_step`."""
    kernel_time_to_jump: ClassVar[bool] = True
    """Its :meth:`time_to_jump` is :func:`restarting_time_to_jump`, in the law table
    (:func:`nhmm.control.law_kernels.law_time_to_jump`)."""

    chart: ChainedChart
    law: AstolfiLaw
    restarts: int = 8
    restart_x1: float | None = None
    eigenvalues: Vec | None = None
    floor: float = 0.0

    def __post_init__(self) -> None:
        if self.law.n != self.chart.n:
            raise ControllerSetupError(
                f"Astolfi law has n = {self.law.n} but the chart has n = {self.chart.n}"
            )
        x1 = math.nan if self.restart_x1 is None else float(self.restart_x1)
        state = [self.law.k, self.restarts, self.floor, x1, 0.0, 0.0, 0.0, 0.0]
        self.set_params(self.chart, [*self._numbers(self.law), *state])
        self._a = int(self.p[2]) + self.law.n + 1

    @staticmethod
    def _numbers(law_: AstolfiLaw) -> list[float]:
        return [law_.k, law_.x1_deadband, *law_.p]

    @property
    def restarted(self) -> int:
        """Restarts made so far."""
        return int(self.p[self._a + _DONE])

    @property
    def active_law(self) -> AstolfiLaw:
        """The law in force (the scenario's, or a restarted one with a slower k)."""
        o, n = int(self.p[2]), self.law.n
        k, band = float(self.p[o]), float(self.p[o + 1])
        return AstolfiLaw(n, k, tuple(float(v) for v in self.p[o + 2 : o + n + 1]), band)

    def plan(self, t: float, q: np.ndarray) -> None:
        """The move has ended at q: the restarted law (:meth:`_restarted_law`) in force."""
        a, o = self._a, int(self.p[2])
        self.p[a + _NEXT] = t + CHECK_EVERY_S
        law_ = self._restarted_law(self.chart.to_chained(q))
        self.p[o : o + self.law.n + 1] = self._numbers(law_)
        self.p[a + _MOVE] = 0.0

    def time_to_jump(self, t: float, q: Vec) -> float:
        """Clock time [s] to the next jump of ζr this law can predict, for the governor
        (:func:`restarting_time_to_jump` at the chained state of q).
        """
        qa = np.asarray(q, dtype=float)
        x = np.empty(self.law.n)
        if not to_chained(self.p, qa, x):
            x = np.asarray(self.chart.to_chained(qa), dtype=float)  # raises off the chart
        return float(restarting_time_to_jump(self.p, float(t), x))

    def _restarted_law(self, x: Vec) -> AstolfiLaw:
        """The fastest k_r whose ξ is predicted within δ/10 of the target at band entry."""
        from scipy.linalg import expm

        n, x1 = self.law.n, x[0]
        xi0 = np.array([x[i] / x1 ** (i - 1) for i in range(1, n)])
        candidate = self.law
        for j in range(1, RESTART_STEPS + 1):
            k = self.law.k * RESTART_RATIO**j
            candidate = AstolfiLaw.from_poles(n, k, self.eigenvalues)
            delta = candidate.x1_deadband
            t_band = np.log(abs(x1) / delta) / k
            xi = expm(lambda_matrix(k, candidate.p) * t_band) @ xi0
            x_band = np.abs(xi) * delta ** np.arange(n - 1)
            if x_band.max() <= 0.1 * delta:
                break
        return candidate


class AstolfiConfig(LawConfig):
    """The ``astolfi`` law's keys (a ``[platform.controller]`` or ``[arm.controller]`` table)."""

    kind: Literal["astolfi"]
    k: Annotated[StrictNum, Rng(1e-3, 1e3)] = Field(description="gain of u1 = -k x1 [1/s]")
    eigenvalues: (
        Annotated[list[Annotated[StrictNum, Rng(-1e3, 1e3)]], Field(max_length=8)] | None
    ) = Field(default=None, description="spectrum of Λ; default all -2")
    x1_deadband: Annotated[StrictNum, Rng(0.0, 1.0)] | None = Field(
        default=None, description="|x1| at or below which u = 0; default from machine epsilon"
    )
    restarts: Annotated[StrictInt, Field(ge=0, le=100)] = Field(
        default=8,
        description="restarts at most when x1 reaches its band before ξ has converged "
        "(0: the paper's law, which then stops there)",
    )
    restart_x1: Annotated[StrictNum, Rng(1e-3, 10.0)] | None = Field(
        default=None,
        description="|x1| to move out to before a restart; default |x1(0)| in [0.1, 1]",
    )
    restart_floor: Annotated[StrictNum, Rng(0.0, 1.0)] | None = Field(
        default=None,
        description="no restart while max |x2..xn| <= this [chart units]; default 0 on the "
        "continuous plants, 1e-6 on mujoco (nhmm.control.astolfi_restarts)",
    )

    @model_validator(mode="after")
    def _negative(self) -> AstolfiConfig:
        if self.eigenvalues is not None and any(e >= 0 for e in self.eigenvalues):
            raise ValueError(f"eigenvalues {self.eigenvalues} must all be < 0")
        return self


@law("astolfi", part="both", config=AstolfiConfig)
def build_astolfi(cfg: AstolfiConfig, setup: PartSetup) -> PartController:
    """Astolfi's discontinuous feedback (eqs. 13–16), with restarts where ξ lags."""
    chart = setup.chart
    law_ = AstolfiLaw.from_poles(chart.n, cfg.k, cfg.eigenvalues, x1_deadband=cfg.x1_deadband)
    if cfg.restarts == 0:
        return Astolfi(chart, law_)
    floor = cfg.restart_floor
    if floor is None:
        floor = SAMPLED_FLOOR if setup.sampled else 0.0
    return RestartingAstolfi(
        chart, law_, cfg.restarts, cfg.restart_x1, cfg.eigenvalues, floor=floor
    )
