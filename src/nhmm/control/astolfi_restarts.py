"""Astolfi's law with restarts: it reaches the target for every gain it accepts; the
``astolfi`` kind of the scenario files (``restarts = 0``: the paper's law).

See the "Restarts" paragraph of :mod:`nhmm.control.astolfi` for the why and
the recipe (the theorem's own for x1(0) = 0): when x1 reaches the band before
ξ has converged, move x1 out with u = (±c, 0) and restart the law with the
fastest k_r whose exact ξ-prediction converges before the band.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, StrictInt, model_validator

from nhmm.config_types import LawConfig, Rng, StrictNum
from nhmm.control.astolfi import Astolfi, AstolfiLaw, lambda_matrix
from nhmm.control.base import PartController, inputs_reference
from nhmm.control.registry import PartSetup, law
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import ChainedChart, Vec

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


@dataclass
class RestartingAstolfi(PartController):
    """Astolfi's law that restarts when x1 reaches its band before ξ has converged.

    See the module doc. The mode (law or move) changes only in :meth:`at_step`, which
    the run loop calls with the measured part configuration before each step, so
    between steps ζr is a pure function of (t, q) as for :class:`Astolfi`.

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

    chart: ChainedChart
    law: AstolfiLaw
    restarts: int = 8
    restart_x1: float | None = None
    eigenvalues: Vec | None = None
    floor: float = 0.0
    restarted: int = field(default=0, init=False)
    """Restarts made so far."""
    _active: Astolfi = field(init=False, repr=False)
    """The law in force, through the chart (the scenario's, or a restarted one)."""
    _move: float = field(default=0.0, init=False, repr=False)
    """x1 to move out to (signed) while moving, else 0."""
    _started: bool = field(default=False, init=False, repr=False)
    _next_check: float = field(default=0.0, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.law.n != self.chart.n:
            raise ControllerSetupError(
                f"Astolfi law has n = {self.law.n} but the chart has n = {self.chart.n}"
            )
        self._active = Astolfi(self.chart, self.law)

    @property
    def active_law(self) -> AstolfiLaw:
        """The law in force (the scenario's, or a restarted one with a slower k)."""
        return self._active.law

    def at_step(self, t: float, q: Vec) -> bool:
        """Switch between the law and the move out of the band; True when the mode changed.

        Looks every :data:`CHECK_EVERY_S` of simulated time: in the band the law is at rest
        (u = 0) and the move's exit may overshoot by that long at its constant rate, and
        the restarted law starts from wherever x1 then is.
        """
        if self._started and t < self._next_check:
            return False
        self._next_check = t + CHECK_EVERY_S
        x = self.chart.to_chained(q)
        if not self._started:
            self._started = True
            if self.restart_x1 is None:
                mag = min(max(abs(x[0]), 0.1), 1.0)
                self.restart_x1 = mag if x[0] >= 0 else -mag
        if self._move:
            if x[0] * self._move >= self._move * self._move:  # out at |x1| >= |restart_x1|
                self._active = Astolfi(self.chart, self._restarted_law(x))
                self._move = 0.0
                return True
            return False
        band = self._active.law.x1_deadband
        if (
            abs(x[0]) <= band
            and self.restarted < self.restarts
            and max(abs(v) for v in x[1:]) > max(band, self.floor)
        ):
            self.restarted += 1
            assert self.restart_x1 is not None
            self._move = float(self.restart_x1)
            return True
        return False

    def time_to_jump(self, t: float, q: Vec) -> float:
        """Clock time [s] to the next jump of ζr this law can predict, for the governor: the
        check at which a move out of the band starts (x1 reaches the band as
        x1 e^{−k t}, while ξ is not within it) or ends (x1 moves at ±k |restart_x1|).
        inf when no restart is due.
        """
        if not self._started:
            return math.inf
        x = self.chart.to_chained(q)
        if self._move:
            rate = abs(self._move) * self.law.k
            sigma = max(abs(self._move) - x[0] * math.copysign(1.0, self._move), 0.0) / rate
        else:
            band = self._active.law.x1_deadband
            if self.restarted >= self.restarts or max(abs(v) for v in x[1:]) <= max(
                band, self.floor
            ):
                return math.inf
            ax1 = abs(x[0])
            sigma = math.log(ax1 / band) / self._active.law.k if ax1 > band else 0.0
        # the mode changes at the first check at or after t + sigma
        at = t + sigma
        n = max(math.ceil((at - self._next_check) / CHECK_EVERY_S - 1e-9), 0)
        return self._next_check + n * CHECK_EVERY_S - t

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

    def _move_inputs(self) -> tuple[float, float]:
        """The move out of the band: u = (±k |restart_x1|, 0), constant."""
        return self._move * self.law.k, 0.0

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The part's ζr at q: the law's, or the move's while a restart moves the part."""
        if self._move:
            return self.chart.zeta_from_inputs(q, self._move_inputs())
        return self._active.zeta_ref(t, q)

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the part at q, along ζ where given (else along q̇ = G ζr)."""
        if self._move:
            return inputs_reference(self.chart, q, self._move_inputs(), (0.0, 0.0), zeta)
        return self._active.reference(t, q, zeta)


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
