r"""The admissible velocities of the full MuJoCo model: q̇ = G(q) ζ over all nv dofs.

ζ = (v, ω, η1, η2) maps to the chassis free joint, the wheel spins, the gear
balls and wheels, the slides and the joints. The gear factors use the contact
radii that the current slide positions give (a wheel pressed into the ball by
its preload touches at R − pen/2), so that every contact and equality row J of
MuJoCo satisfies J G = 0 to rounding (``tests/test_mujoco_plant.py``). Ġζ, the
derivative of G along the motion times ζ, is what the exact linearization's
C* ζ needs.
"""

from __future__ import annotations

from math import cos, sin

import mujoco
import numpy as np

from nhmm.geometry import yaw_of
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.state import NZETA, Z


class AdmissibleVelocities:
    """G(q) and Ġζ of one compiled model.

    Args:
        model: The compiled model.
        index: Its named indices.
        ratios: The gear ratios a2, a3 of its trains.
    """

    def __init__(self, model: mujoco.MjModel, index: ModelIndex, ratios: GearRatios) -> None:
        self.model, self.n, self.ratios = model, index, ratios

    def rolling_radius(self, d: mujoco.MjData) -> float:
        """Platform wheel radius at the contact point: MuJoCo puts the point mid-penetration,
        so with the axle at height z the wheel rolls on (r + z) / 2.
        """
        return 0.5 * (self.n.wheel_radius + float(d.qpos[self.n.root_q + 2]))

    def gear_factors(self, d: mujoco.MjData) -> list[float]:
        """(c_in, f_cos, f_sin) of gear 1, then of gear 2, from the contact radii R − pen/2
        of their three contacts (pen from the slide positions).
        """
        n = self.n
        half_pen = 0.5 * (d.qpos[n.slide_q] - n.slide_gap)
        rb = (n.ball_radius - half_pen).tolist()
        rw = (n.gear_wheel_radius - half_pen).tolist()
        out: list[float] = []
        for j in (0, 3):  # input, cos, sin of one gear
            c_in = rw[j] / rb[j]
            out += [c_in, rb[j + 1] / rw[j + 1] * c_in, rb[j + 2] / rw[j + 2] * c_in]
        return out

    def _ball_rot(self, d: mujoco.MjData, i: int) -> np.ndarray:
        adr = self.n.ball_q[i - 1]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, d.qpos[adr : adr + 4])
        return R.reshape(3, 3)

    def G_and_Gdot(
        self, d: mujoco.MjData, zeta: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """G (nv, 4) at the state of ``d`` (after ``mj_kinematics``: the chassis' xmat), and
        Ġζ (nv,) along q̇ = G ζ (zeros if ``zeta`` is None).
        """
        m, n = self.model, self.n
        G = np.zeros((m.nv, NZETA))
        gdz = np.zeros(m.nv)
        v, w, e1, e2 = (0.0, 0.0, 0.0, 0.0) if zeta is None else list(map(float, zeta))
        if n.has_platform:
            th = yaw_of(d.qpos[n.root_q + 3 : n.root_q + 7])
            c, s = cos(th), sin(th)
            a = n.root_v
            G[a, Z.V], G[a + 1, Z.V] = c, s
            G[a + 3 : a + 6, Z.OMEGA] = d.xmat[n.chassis, 6:9]  # Rᵀ e_z: world z in the body
            r, b = self.rolling_radius(d), n.half_track
            G[n.wheel_v[0], Z.V], G[n.wheel_v[0], Z.OMEGA] = 1 / r, -b / r
            G[n.wheel_v[1], Z.V], G[n.wheel_v[1], Z.OMEGA] = 1 / r, b / r
            gdz[a], gdz[a + 1] = -v * w * s, v * w * c
        if n.has_arm:
            t1, t2 = float(d.qpos[n.joint_q[0]]), float(d.qpos[n.joint_q[1]])
            c1, s1, c2, s2 = cos(t1), sin(t1), cos(t2), sin(t2)
            cin1, fc1, fs1, cin2, fc2, fs2 = self.gear_factors(d)
            a2, a3 = self.ratios.a2, self.ratios.a3
            # rates per unit η2 (η1 only drives joint 1 and the spin of ball 1), rows in the
            # order of ETA2_ROWS
            rho2 = fc1 * c1  # gear 2 input = gear 1 cos-wheel
            G[n.joint_v[0], Z.ETA1] = 1.0
            G[n.eta2_rows, Z.ETA2] = (
                1.0,
                fc1 * c1,
                -fs1 * s1,
                a2 * fs1 * s1,
                rho2,
                fc2 * c2 * rho2,
                -fs2 * s2 * rho2,
                a3 * fs2 * s2 * rho2,
            )
            # balls: ω in the parent frame = (carrier rate, -c_in · input rate, 0); qvel: ball frame
            # (Rᵀ w = w_x R[0] + w_y R[1] + w_z R[2] with R[i] the rows of the ball's rotation)
            R1, R2 = self._ball_rot(d, 1), self._ball_rot(d, 2)
            b1, b2 = n.ball_v
            G[b1 : b1 + 3, Z.ETA1] = R1[0]
            G[b1 : b1 + 3, Z.ETA2] = -cin1 * R1[1]
            G[b2 : b2 + 3, Z.ETA2] = (a2 * fs1 * s1) * R2[0] - (cin2 * rho2) * R2[1]
            if zeta is not None:
                t1d = e1
                t2d = a2 * fs1 * s1 * e2
                rho2d = -fc1 * s1 * t1d * e2  # d/dt(rho2) η2 along the motion
                gdz[n.eta2_rows] = (  # d/dt of the rows above, times η2
                    0.0,
                    -fc1 * s1 * t1d * e2,
                    -fs1 * c1 * t1d * e2,
                    a2 * fs1 * c1 * t1d * e2,
                    rho2d,
                    fc2 * (-s2 * t2d * rho2 * e2 + c2 * rho2d),
                    -fs2 * (c2 * t2d * rho2 * e2 + s2 * rho2d),
                    a3 * fs2 * (c2 * t2d * rho2 * e2 + s2 * rho2d),
                )
                # d/dt(Rᵀ ω_parent) = Rᵀ ω̇_parent (the Ṙᵀ term is ω_ball × ω_ball = 0)
                gdz[b1 : b1 + 3] = 0.0
                gdz[b2 : b2 + 3] = (a2 * fs1 * c1 * t1d * e2) * R2[0] - (cin2 * rho2d) * R2[1]
        return G, gdz
