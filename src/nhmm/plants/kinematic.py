r"""The kinematic plant: ζ = ζr exactly (the paper's "hypothetical" curves).

It integrates the closed loop q̇ = G(q) ζr(t, q) with classical fixed-step
RK4, evaluating the controller at the stage points, i.e. the continuous-time
kinematic closed loop, not a sampled-data one. Error O(h⁴) on smooth laws.
The first and last stages are evaluated just inside the step (one ulp), so
a law scheduled to switch at a step boundary (the NCS plan ending at T) is
integrated with its one-sided limits; time is kept as k·dt (no drift);
for the discontinuous laws see the step bound of each (e.g.
:meth:`nhmm.control.ZhangHirschorn.max_step`), which the runner enforces.
"""

from __future__ import annotations

from math import inf, nextafter

import numpy as np

from nhmm.control.base import RobotController
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.kinematics.robot import qdot
from nhmm.plants.base import Plant
from nhmm.state import NQ, NZETA


class KinematicPlant(Plant):
    """ζ = ζr; RK4 of q̇ = G(q) ζr(t, q)."""

    name = "kinematic"
    zeta_is_reference = True

    def __init__(self, ratios: GearRatios) -> None:
        self.ratios = ratios
        self._t = 0.0
        self._k = 0
        self._q = [0.0] * NQ
        self._controller: RobotController | None = None

    def reset(self, q0: np.ndarray, zeta0: np.ndarray | None = None) -> None:
        """Start at q0; ζ is ζr by definition, so ``zeta0`` is ignored."""
        self._t = 0.0
        self._k = 0
        self._q = [float(v) for v in q0]
        self._controller = None

    def step(self, controller: RobotController, dt: float) -> None:
        """One control step of ``dt`` [s]: classical Runge–Kutta (RK4) of q̇ = G(q) ζr(t, q)."""
        t, q, r = self._t, self._q, self.ratios
        zr = controller.zeta_ref
        z1 = zr(nextafter(t, inf), q)
        k1 = qdot(q, z1, r)
        h2 = 0.5 * dt
        q2 = [a + h2 * b for a, b in zip(q, k1, strict=True)]
        k2 = qdot(q2, zr(t + h2, q2), r)
        q3 = [a + h2 * b for a, b in zip(q, k2, strict=True)]
        k3 = qdot(q3, zr(t + h2, q3), r)
        q4 = [a + dt * b for a, b in zip(q, k3, strict=True)]
        k4 = qdot(q4, zr(nextafter(t + dt, -inf), q4), r)
        h6 = dt / 6.0
        self._q = [
            a + h6 * (b + 2.0 * c + 2.0 * d + e)
            for a, b, c, d, e in zip(q, k1, k2, k3, k4, strict=True)
        ]
        self._controller = controller
        self._k += 1
        self._t = self._k * dt

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self._t

    @property
    def q(self) -> np.ndarray:
        """Configuration q (8,)."""
        return np.array(self._q)

    @property
    def zeta(self) -> np.ndarray:
        """ζ = ζr(t, q) of the controller of the last step (zeros before the first step)."""
        if self._controller is None:
            return np.zeros(NZETA)
        return np.array(self._controller.zeta_ref(self._t, self._q))
