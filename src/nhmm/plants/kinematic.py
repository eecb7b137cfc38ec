r"""The kinematic plant: ζ = ζr exactly (the paper's "hypothetical" curves).

It integrates the closed loop q̇ = G(q) ζr(t, q) with classical fixed-step
RK4, evaluating the controller at the stage points, i.e. the continuous-time
kinematic closed loop, not a sampled-data one. Error O(h⁴) on smooth laws.
The first and last stages are evaluated just inside the step (one ulp), so
a law scheduled to switch at a step boundary (the NCS plan ending at T) is
integrated with its one-sided limits; time is kept as k·dt (no drift);
for the discontinuous laws see the step bound of each (e.g.
:meth:`nhmm.control.ZhangHirschorn.max_step`), which the runner enforces.

A controller whose both laws are compiled runs natively (:meth:`KinematicPlant.run_steps`:
whole stretches of steps and logged rows in one compiled call,
:mod:`nhmm.plants.kinematic_native`), with the same bits as the Python loop where both
evaluate the same compiled laws (``tests/test_kinematic_native.py``).
"""

from __future__ import annotations

from math import inf, nextafter

import numpy as np

from nhmm.compiled import load
from nhmm.control.base import RobotController
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.kinematics.robot import qdot
from nhmm.plants.base import Plant, RunLog
from nhmm.state import NQ, NZETA

NATIVE = "nhmm.plants.kinematic_native"
"""The kernel module of the native path."""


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

    def why_not_native(self, controller: RobotController) -> str | None:
        """Why :meth:`run_steps` cannot run ``controller`` natively (a sentence), or None:
        it can when both its laws are compiled
        (:meth:`~nhmm.control.base.RobotController.compiled_laws`) and the kernels load.
        """
        if type(controller) is not RobotController:
            return f"the controller is a {type(controller).__name__}, not a RobotController"
        if load(NATIVE) is None:
            return "the compiled path is off (NHMM_COMPILED=0) or numba cannot load here"
        if controller.compiled_laws() is None:
            return "a part's law is not compiled (a law in Python, or one that re-plans in Python)"
        return None

    def run_steps(self, controller: RobotController, dt: float, n: int, log: RunLog) -> None:
        """:meth:`Plant.run_steps`: natively where :meth:`why_not_native` is None, else the
        Python loop. The native stretch stops before a step whose plan the law makes in
        Python or whose law is off its chart, and at a row that fails the state check:
        the Python loop takes that step, or logs that row (making the plan, or raising
        the error the Python loop raises at the same step), and the stretch goes on. A
        run that records from its rows (``log.record_every``) logs each row in Python.
        """
        kernels = load(NATIVE) if type(controller) is RobotController else None
        laws = controller.compiled_laws() if kernels is not None else None
        if kernels is None or laws is None:
            return Plant.run_steps(self, controller, dt, n, log)
        if log.k == 0 and log.rows == 0:
            log.instant()
        (kp, pp), (ka, pa) = laws
        write_rows = log.record_every == 0
        rows = np.array([log.rows], dtype=np.int64)
        logs = (rows, log.t, log.q, log.zeta, log.zeta_ref, log.zeta_ref_dot)
        has_arm = bool(getattr(log, "has_arm", True))
        end = log.k + n
        while log.k < end:
            q = np.array(self._q, dtype=float)
            rows[0] = log.rows
            status, done = kernels.run_stretch(
                (kp, pp, ka, pa), self.ratios.a2, self.ratios.a3, dt, q, (self._k, log.k),
                end - log.k, log.every, controller.replans, has_arm, write_rows, logs,
            )  # fmt: skip
            self._q, self._controller = q.tolist(), controller
            self._k += done
            self._t = self._k * dt
            log.k += done
            controller.forget()  # the laws' state may have moved under the memo
            if rows[0] > log.rows:
                log.rows = int(rows[0])
                log.written(log.rows, None)
            if status == kernels.STEP:  # the Python loop's step: a plan, or the error
                Plant.run_steps(self, controller, dt, 1, log)
            elif status == kernels.ROW:  # the Python loop's row: recorded, or the error
                log.instant()
        return None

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
