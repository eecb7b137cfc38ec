"""The compiled path's reads of the state (:mod:`.step_kernels`): a model's indices packed for
:func:`.kernels.admissible` and :func:`.kernels.read_qz`, and
:class:`.mujoco.configuration.Configuration`'s twin whose reads of q and ζ are one kernel call."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from nhmm.plants.mujoco.configuration import Configuration
from nhmm.plants.mujoco.index import ModelIndex

if TYPE_CHECKING:
    from nhmm.plants.mujoco.compiled.step_kernels import StepKernels
    from nhmm.plants.mujoco.plant import MujocoPlant


class FastConfiguration(Configuration):
    """:class:`.mujoco.configuration.Configuration` whose reads of q and ζ are one kernel call
    (:func:`.kernels.read_qz`); writing and settling are the reference's."""

    def bind(self, kernels: StepKernels) -> FastConfiguration:
        self._k = kernels
        return self

    def _read(self, d: mujoco.MjData, gear_wheels: bool) -> tuple[np.ndarray, np.ndarray]:
        k = self._k
        q, z = np.empty(8), np.empty(4)
        k.k.read_qz(d.qpos, d.qvel, k.ip, k.fp, gear_wheels, q, z)
        return q, z

    def read_q(self, d: mujoco.MjData) -> np.ndarray:
        return self._read(d, False)[0]

    def q_feedback(self, d: mujoco.MjData, arm_feedback: str) -> np.ndarray:
        return self._read(d, arm_feedback == "gear_wheels")[0]

    def read_zeta(self, d: mujoco.MjData) -> np.ndarray:
        return self._read(d, False)[1]

    def read_q_zeta(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        return self._read(d, False)


def pack(n: ModelIndex, plant: MujocoPlant) -> tuple[np.ndarray, np.ndarray]:
    """The model's indices and lengths for :func:`.kernels.admissible` (its I_* / F_*)."""
    from nhmm.plants.mujoco.compiled import kernels as k

    ip = np.zeros(k.I_LEN, dtype=np.int64)
    fp = np.zeros(k.F_LEN)
    ip[k.I_PLATFORM], ip[k.I_ARM] = n.has_platform, n.has_arm
    ip[k.I_GEAR_WHEELS] = plant.arm_feedback == "gear_wheels"
    fp[k.F_A2], fp[k.F_A3] = plant.ratios.a2, plant.ratios.a3
    if n.has_platform:
        ip[k.I_ROOT_Q], ip[k.I_ROOT_V], ip[k.I_CHASSIS] = n.root_q, n.root_v, n.chassis
        ip[k.I_WHEEL_V0], ip[k.I_WHEEL_V1] = n.wheel_v
        fp[k.F_WHEEL_R], fp[k.F_HALF_TRACK] = n.wheel_radius, n.half_track
    if n.has_arm:
        ip[k.I_JOINT_Q : k.I_JOINT_Q + 3] = n.joint_q
        ip[k.I_JOINT_V0] = n.joint_v[0]
        ip[k.I_PHI_Q], ip[k.I_RHO_Q] = n.jq("gear2_cos_wheel"), n.jq("gear1_input_wheel")
        ip[k.I_SIN1_Q], ip[k.I_SIN2_Q] = n.jq("gear1_sin_wheel"), n.jq("gear2_sin_wheel")
        ip[k.I_BALL_Q0], ip[k.I_BALL_Q1] = n.ball_q
        ip[k.I_BALL_V0], ip[k.I_BALL_V1] = n.ball_v
        ip[k.I_ETA2_ROWS : k.I_ETA2_ROWS + 8] = n.eta2_rows
        ip[k.I_SLIDE_Q : k.I_SLIDE_Q + 6] = n.slide_q
        fp[k.F_BALL_R], fp[k.F_GEAR_R] = n.ball_radius, n.gear_wheel_radius
        fp[k.F_SLIDE_GAP : k.F_SLIDE_GAP + 6] = n.slide_gap
    return ip, fp
