r"""Exact-linearization dynamic controller (paper §6) and the starred terms of eq. 7.

With q̇ = G(q) ζ over all MuJoCo degrees of freedom,

.. math::
    Q^* = G^T M G,\quad B^* = G^T B,\quad C^*\zeta + D^* = G^T (M \dot G \zeta + b - f_p),

where M is MuJoCo's mass matrix (``mj_fullM``), b the bias forces
(Coriolis, centrifugal, gravity; ``mj_rne`` with q̈ = Ġζ returns M Ġζ + b in
one call), f_p the passive forces (springs, damping) and B the actuator
moments. Constraint forces drop out: every constraint row J has J G = 0, so
Gᵀ Jᵀ λ = 0. The control law is

.. math:: \tau = (B^*)^{-1}\big(Q^*(\dot\zeta_r - K_m (\zeta - \zeta_r)) + C^*\zeta + D^*\big).

On the reduced dynamics it gives ė = −K_m e with e = ζ − ζr. At a
discontinuity of ζr (Astolfi's band, Zhang–Hirschorn's switch, the end of the
NCS plan) ζ̇r is the one-sided analytic derivative (no impulse); the jump Δζr
then enters through e and kicks τ by (B*)⁻¹ Q* K_m Δζr, which is finite.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nhmm.errors import ControllerSetupError


@dataclass(frozen=True)
class Starred:
    """Q* (k, k), B* (k, k), C*ζ + D* (k,) over the k active auxiliary velocities."""

    Q: np.ndarray
    B: np.ndarray
    CD: np.ndarray


def _moments(m: mujoco.MjModel, d: mujoco.MjData, actuators: list[int]) -> np.ndarray:
    """B, shape (nv, k), densified from ``d.actuator_moment`` (position stage done)."""
    moment = np.zeros((m.nu, m.nv))
    mujoco.mju_sparse2dense(
        moment, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind
    )
    return moment[actuators].T.copy()


def actuator_moments(m: mujoco.MjModel, d: mujoco.MjData, actuators: list[int]) -> np.ndarray:
    """B, shape (nv, k): the generalized force per unit control of each motor.

    For motors on joints (the models' only kind) B is constant: compute it once (it runs
    the position stage on ``d``).
    """
    mujoco.mj_fwdPosition(m, d)
    return _moments(m, d, actuators)


def starred_terms(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    G: np.ndarray,
    gdot_zeta: np.ndarray,
    actuators: list[int],
    B: np.ndarray | None = None,
) -> Starred:
    """The starred terms at the state in ``d`` (positions and velocities stages done).

    Args:
        m: The model.
        d: Its data after ``mj_step1`` or ``mj_forward``.
        G: Admissible velocity basis of the active ζ, shape (nv, k).
        gdot_zeta: Ġ ζ, shape (nv,).
        actuators: The k motors, in the order of ζ's active components.
        B: Their moments (:func:`actuator_moments`), when known; else read from ``d``.
    """
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    saved = d.qacc.copy()
    d.qacc[:] = gdot_zeta
    res = np.zeros(m.nv)
    mujoco.mj_rne(m, d, 1, res)
    d.qacc[:] = saved
    res += m.dof_armature * gdot_zeta  # RNE's M q̈ leaves out the armature that mj_fullM has
    if B is None:
        B = _moments(m, d, actuators)
    Gt = G.T
    return Starred(Q=Gt @ M @ G, B=Gt @ B, CD=Gt @ (res - d.qfrc_passive))


@dataclass(frozen=True)
class ExactLinearization:
    """τ = (B*)⁻¹ (Q*(ζ̇r − Km e) + C*ζ + D*).

    Args:
        Km: Gain [1/s], > 0 (the paper uses 200).
    """

    Km: float

    def __post_init__(self) -> None:
        if not (self.Km > 0):
            raise ControllerSetupError(f"exact linearization gain Km = {self.Km!r}: must be > 0")

    def torque(
        self, s: Starred, zeta: np.ndarray, zeta_ref: np.ndarray, zeta_ref_dot: np.ndarray
    ) -> np.ndarray:
        """Motor torques for the active ζ components (all arrays of length k)."""
        e = zeta - zeta_ref
        return np.linalg.solve(s.B, s.Q @ (zeta_ref_dot - self.Km * e) + s.CD)

    @staticmethod
    def acceleration(s: Starred, tau: np.ndarray) -> np.ndarray:
        """ζ̇ of the reduced dynamics (7) under τ."""
        return np.linalg.solve(s.Q, s.B @ tau - s.CD)
