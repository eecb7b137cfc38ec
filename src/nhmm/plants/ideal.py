r"""The ``ideal`` plant: the reduced dynamics (7) with the constraints exact.

State (q, ζ): the paper's coordinates and auxiliary velocities. Each
evaluation builds the MuJoCo configuration that q implies (every gear
wheel consistent, preloads settled), sets q̇ = G(q) ζ, and takes M, the
bias and passive forces and the actuator moments from the same MJCF as the
``mujoco`` plant; then

.. math:: Q^*\dot\zeta + C^*\zeta + D^* = B^*\tau,\qquad \dot q = G(q)\zeta \ \text{(eq. 8)}.

Nothing can slip: the constraints hold by construction. The cascade
(kinematic controller → exact linearization) is evaluated at every RK4
stage, so this is the continuous-time closed loop; torques are not limited
(the paper's assumption; the mujoco plant clips them to the motors' ranges).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.dynamic import ExactLinearization, starred_terms
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.kinematics.robot import qdot
from nhmm.model import ModelScales, Parts, RobotModel
from nhmm.plants.base import Plant
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.state import NZETA


class IdealPlant(Plant):
    """Reduced dynamics with exact constraints, driven by exact linearization."""

    name = "ideal"

    def __init__(
        self,
        ratios: GearRatios,
        parts: Parts,
        dynamic: ExactLinearization,
        scales: ModelScales | None = None,
    ) -> None:
        self.ratios = ratios
        self.mp = MujocoPlant(ratios, parts, scales=scales)
        self.model = self.mp.model
        self.active = self.mp.active
        self.dynamic = dynamic
        self._t = 0.0
        self._k = 0
        self._q = np.zeros(8)
        self._zeta = np.zeros(NZETA)
        self._tau = np.zeros(len(self.active))

    def reset(self, q0: np.ndarray, zeta0: np.ndarray | None = None) -> None:
        """Start afresh at q0 with ζ0 (default 0) at t = 0."""
        self._t, self._k = 0.0, 0
        self._q = np.asarray(q0, dtype=float).copy()
        self._zeta = np.zeros(NZETA)
        if zeta0 is not None:
            self._zeta[self.active] = np.asarray(zeta0)[self.active]

    def _load(self, q: np.ndarray, zeta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Put (q, q̇ = G ζ) into the MuJoCo data and compute what the starred terms need:
        kinematics, the mass matrix, actuator moments, body velocities, passive forces.
        No collision or constraint stage (the constraints hold by construction).

        Returns:
            G (nv, 4) and Ġζ (nv,) at q.
        """
        m, d = self.model, self.mp.data
        self.mp.set_qpos(q)
        mujoco.mj_kinematics(m, d)
        G, gdz = self.mp.G_and_Gdot(zeta)
        d.qvel[:] = G @ zeta
        mujoco.mj_comPos(m, d)
        mujoco.mj_tendon(m, d)
        mujoco.mj_crb(m, d)
        mujoco.mj_transmission(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_passive(m, d)
        return G, gdz

    def rhs(
        self, controller: RobotController, t: float, q: np.ndarray, zeta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q̇, ζ̇, τ) of the closed loop at (t, q, ζ)."""
        G, gdz = self._load(q, zeta)
        a = self.active
        acts = self.mp.motors.actuators
        s = starred_terms(self.model, self.mp.data, G[:, a], gdz, acts, self.mp.B)
        zr, zrd = controller.reference(t, q, zeta)
        tau = self.dynamic.torque(s, zeta[a], zr[a], zrd[a])
        zdot = np.zeros(NZETA)
        zdot[a] = self.dynamic.acceleration(s, tau)
        return np.asarray(qdot(q, zeta, self.ratios)), zdot, tau

    def step(self, controller: RobotController, dt: float) -> None:
        """One control step of ``dt`` [s]: classical Runge–Kutta (RK4) on the reduced dynamics."""
        t, q, z = self._t, self._q, self._zeta
        h2 = 0.5 * dt
        q1, z1, tau = self.rhs(controller, t, q, z)
        q2, z2, _ = self.rhs(controller, t + h2, q + h2 * q1, z + h2 * z1)
        q3, z3, _ = self.rhs(controller, t + h2, q + h2 * q2, z + h2 * z2)
        q4, z4, _ = self.rhs(controller, t + dt, q + dt * q3, z + dt * z3)
        self._q = q + dt / 6 * (q1 + 2 * q2 + 2 * q3 + q4)
        self._zeta = z + dt / 6 * (z1 + 2 * z2 + 2 * z3 + z4)
        self._tau = tau
        self._k += 1
        self._t = self._k * dt

    def torques(self) -> dict[str, float]:
        """The exact linearization's torques [N m] of the last step, by motor name."""
        return dict(zip(self.mp.motors.names, self._tau.tolist(), strict=True))

    @property
    def robot_model(self) -> RobotModel:
        """The MuJoCo model the plant's dynamics come from."""
        return self.mp.robot

    def mj_state(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """The evaluated model posed at the current q."""
        self.mp.pose(self._q)
        return self.mp.model, self.mp.data

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses of the current q, from the model this plant evaluates."""
        return self.mp.pose(self._q)

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self._t

    @property
    def q(self) -> np.ndarray:
        """Configuration q (8,)."""
        return self._q.copy()

    @property
    def zeta(self) -> np.ndarray:
        """ζ (4,)."""
        return self._zeta.copy()
