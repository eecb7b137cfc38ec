"""Astolfi's law with restarts: it reaches the target for every gain it accepts.

See the "Restarts" paragraph of :mod:`nhmm.control.astolfi` for the why and
the recipe (the theorem's own for x1(0) = 0): when x1 reaches the band before
ξ has converged, move x1 out with u = (±c, 0) and restart the law with the
fastest k_r whose exact ξ-prediction converges before the band.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nhmm.control.astolfi import Astolfi, AstolfiLaw, lambda_matrix
from nhmm.control.base import inputs_reference
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import ChainedChart, Vec

RESTART_RATIO = 0.8
"""Restarted laws try k_r = k·0.8^j, j = 1, 2, ... (see module doc)."""
CHECK_EVERY_S = 0.005
"""How often [s of simulated time] :meth:`RestartingAstolfi.at_step` looks at the state."""
RESTART_STEPS = 40
"""How many of those k_r are tried (down to k·0.8^40 ≈ 1.3e-4 k)."""


@dataclass
class RestartingAstolfi:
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
    """

    chart: ChainedChart
    law: AstolfiLaw
    restarts: int = 8
    restart_x1: float | None = None
    eigenvalues: Vec | None = None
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
        the restarted law starts from wherever x1 then is."""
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
            and max(abs(v) for v in x[1:]) > band
        ):
            self.restarted += 1
            assert self.restart_x1 is not None
            self._move = float(self.restart_x1)
            return True
        return False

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
        if self._move:
            return self.chart.zeta_from_inputs(q, self._move_inputs())
        return self._active.zeta_ref(t, q)

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        if self._move:
            return inputs_reference(self.chart, q, self._move_inputs(), (0.0, 0.0), zeta)
        return self._active.reference(t, q, zeta)
