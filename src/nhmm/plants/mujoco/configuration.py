"""The paper's coordinates in and out of MuJoCo: q (8,) ↔ qpos, ζ (4,) ← qvel.

Coordinates (paper): (x, y, θ) from the chassis free joint (the chassis origin
is the axle midpoint); θ1..θ3 the arm joints; φ the angle of gear 2's
cos-wheel; ρ the angle of gear 1's input wheel. ζ = (v, ω, η1, η2) with v the
axle midpoint's speed along the heading, ω the yaw rate, η1 = θ̇1, η2 = ρ̇.
A configuration fixes every gear wheel (θ2 = −a2 · gear 1's sin-wheel,
θ3 = −a3 · gear 2's sin-wheel); slides and chassis height sit at the static
equilibrium found once per model (:meth:`Configuration.settled`).
"""

from __future__ import annotations

import hashlib
from math import cos, sin

import mujoco
import numpy as np

from nhmm.geometry import yaw_of
from nhmm.kinematics.ncs_arm import GearRatios, check_in_chart
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.state import NQ, NZETA, Q, Z

SETTLE_FREE_S = 1.0
"""Free steps [s] that let the chassis come to rest on its sprung casters when settling."""

_SETTLED: dict[bytes, dict[str, float]] = {}
"""Settled values by the digest of the model's saved bytes: a process's runs on one model (a
study that varies starts, targets or gains) settle it once. Settling is a function of the
model alone (MuJoCo is deterministic, and :meth:`Configuration._settle` starts from
``mj_resetData``), so a memo hit gives the very same numbers."""
SETTLED_CAP = 64
"""Models :data:`_SETTLED` holds at most (emptied when full)."""


def model_digest(model: mujoco.MjModel) -> bytes:
    """SHA-256 of ``mj_saveModel``'s bytes: equal for bit-identical models only."""
    buf = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buf)
    return hashlib.sha256(buf.tobytes()).digest()


class Configuration:
    """Reads and writes (q, ζ) for one compiled model.

    Args:
        model: The compiled model.
        index: Its named indices.
        ratios: The gear ratios a2, a3 of its trains.
        d: Scratch data to settle the preloads in (reset afterwards).
    """

    def __init__(
        self, model: mujoco.MjModel, index: ModelIndex, ratios: GearRatios, d: mujoco.MjData
    ) -> None:
        self.model, self.n, self.ratios = model, index, ratios
        key = model_digest(model)
        settled = _SETTLED.get(key)
        if settled is None:
            settled = self._settle(d)
            if len(_SETTLED) >= SETTLED_CAP:
                _SETTLED.clear()
            _SETTLED[key] = settled
        else:
            mujoco.mj_resetData(model, d)  # as _settle leaves it
        self._settled = dict(settled)
        pitch = self._settled.get("pitch", 0.0)
        self._tilt = np.array([cos(pitch / 2), 0.0, sin(pitch / 2), 0.0])
        """The chassis' settled pitch on its supports, as a quaternion (no yaw, no roll)."""

    @property
    def settled(self) -> dict[str, float]:
        """Chassis height ``z`` [m] and ``pitch`` [rad], slide positions ``slide<i>_<wheel>``
        [m], at rest.
        """
        return dict(self._settled)

    def _settle(self, d: mujoco.MjData) -> dict[str, float]:
        """Static equilibrium of the preloads and of the chassis on the floor, at home.

        0.3 s of steps with q̇ reset to zero each step: the slides and the chassis height
        settle under their forces while nothing is allowed to move off home.
        """
        m, n = self.model, self.n
        mujoco.mj_resetData(m, d)
        for _ in range(int(0.3 / m.opt.timestep)):
            d.qvel[:] = 0.0
            mujoco.mj_step(m, d)
        out: dict[str, float] = {}
        if n.has_arm:
            for i in (1, 2):
                for w in ("input", "cos", "sin"):
                    out[f"slide{i}_{w}"] = float(d.qpos[n.jq(f"gear{i}_{w}_slide")])
        if n.has_platform:
            # the chassis' height and tilt on its supports (the sprung casters let it pitch):
            # free steps from there, until it rests
            for _ in range(int(SETTLE_FREE_S / m.opt.timestep)):
                mujoco.mj_step(m, d)
            out["z"] = float(d.qpos[n.root_q + 2])
            quat = d.qpos[n.root_q + 3 : n.root_q + 7].copy()
            yaw = yaw_of(quat)
            untwist = np.array([cos(yaw / 2), 0.0, 0.0, -sin(yaw / 2)])
            tilt = np.zeros(4)
            mujoco.mju_mulQuat(tilt, untwist, quat)
            # the pitch only: G takes the wheels' axis as level (a roll of 2e-6 rad, from the
            # arm's asymmetry, would break J G = 0 at 1e-7; the contacts settle it in a step)
            out["pitch"] = 2.0 * float(np.arctan2(tilt[2], tilt[0]))
        mujoco.mj_resetData(m, d)
        return out

    def write_qpos(self, d: mujoco.MjData, q: np.ndarray) -> None:
        """Set qpos to configuration q (shape (8,)): every gear wheel agreeing with it, slides
        and chassis height at their settled values. Refuses q outside the arm's chart.
        """
        n = self.n
        if n.has_platform:
            d.qpos[n.root_q : n.root_q + 3] = [q[Q.X], q[Q.Y], self._settled["z"]]
            th = q[Q.THETA]
            mujoco.mju_mulQuat(
                d.qpos[n.root_q + 3 : n.root_q + 7],
                np.array([cos(th / 2), 0.0, 0.0, sin(th / 2)]),
                self._tilt,
            )
        if n.has_arm:
            check_in_chart(q[Q.THETA1], q[Q.THETA2])
            for i, qa in enumerate(n.joint_q):
                d.qpos[qa] = q[Q.THETA1 + i]
            for i in (1, 2):
                for w in ("input", "cos", "sin"):
                    d.qpos[n.jq(f"gear{i}_{w}_slide")] = self._settled[f"slide{i}_{w}"]
            d.qpos[n.jq("gear1_sin_wheel")] = -q[Q.THETA2] / self.ratios.a2
            d.qpos[n.jq("gear2_sin_wheel")] = -q[Q.THETA3] / self.ratios.a3
            d.qpos[n.jq("gear2_cos_wheel")] = q[Q.PHI]
            d.qpos[n.jq("gear1_input_wheel")] = q[Q.RHO]

    def read_q(self, d: mujoco.MjData) -> np.ndarray:
        """Configuration q (shape (8,)) of the state in ``d``."""
        n = self.n
        q = np.zeros(NQ)
        if n.has_platform:
            q[Q.X : Q.Y + 1] = d.qpos[n.root_q : n.root_q + 2]
            q[Q.THETA] = yaw_of(d.qpos[n.root_q + 3 : n.root_q + 7])
        if n.has_arm:
            q[Q.THETA1 : Q.THETA3 + 1] = d.qpos[n.joint_q]
            q[Q.PHI] = d.qpos[n.jq("gear2_cos_wheel")]
            q[Q.RHO] = d.qpos[n.jq("gear1_input_wheel")]
        return q

    def q_feedback(self, d: mujoco.MjData, arm_feedback: str) -> np.ndarray:
        """What the kinematic controller is given: q, with θ2, θ3 read at the joints
        (``arm_feedback = "joints"``) or at the gear wheels that drive them through the
        trains, θ2 = −a2 · (gear 1 sin-wheel), θ3 = −a3 · (gear 2 sin-wheel)
        (``"gear_wheels"``; they differ by the trains' deflection).
        """
        q = self.read_q(d)
        if arm_feedback == "gear_wheels" and self.n.has_arm:
            n = self.n
            q[Q.THETA2] = -self.ratios.a2 * d.qpos[n.jq("gear1_sin_wheel")]
            q[Q.THETA3] = -self.ratios.a3 * d.qpos[n.jq("gear2_sin_wheel")]
        return q

    def read_q_zeta(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`read_q`, :meth:`read_zeta`)."""
        return self.read_q(d), self.read_zeta(d)

    def read_zeta(self, d: mujoco.MjData) -> np.ndarray:
        """ζ from qpos and qvel alone (valid after mj_step2 too, when xmat is a step old)."""
        n = self.n
        z = np.zeros(NZETA)
        if n.has_platform:
            a = n.root_q
            w, x, y, qz = quat = d.qpos[a + 3 : a + 7].tolist()
            th = yaw_of(quat)
            vx, vy, _, wx, wy, wz = d.qvel[n.root_v : n.root_v + 6].tolist()
            z[Z.V] = cos(th) * vx + sin(th) * vy
            # yaw rate: the body angular velocity along world z, i.e. row 3 of R(quat)
            z[Z.OMEGA] = (
                2 * (x * qz - w * y) * wx
                + 2 * (y * qz + w * x) * wy
                + (1 - 2 * (x * x + y * y)) * wz
            )
        if n.has_arm:
            z[Z.ETA1] = d.qvel[n.joint_v[0]]
            z[Z.ETA2] = d.qvel[n.eta2_rows[0]]
        return z
