"""The compiled path's reads of the state: the configuration whose reads of q and ζ are
one kernel call (:func:`.kernels.read_qz`, over the model's :data:`.arguments.PARAMS`).
"""

from __future__ import annotations

from types import ModuleType

import mujoco
import numpy as np

from nhmm.plants.mujoco.configuration import Configuration


class FastConfiguration(Configuration):
    """:class:`.mujoco.configuration.Configuration` whose reads of q and ζ are one kernel call
    (:func:`.kernels.read_qz`); writing and settling are the reference's.
    """

    def bind(self, k: ModuleType, par: np.ndarray) -> FastConfiguration:
        """Read through kernel module ``k`` with the model's parameters ``par`` (shape (1,))."""
        self._read_qz, self._par = k.read_qz, par
        return self

    def _read(self, d: mujoco.MjData, gear_wheels: bool) -> tuple[np.ndarray, np.ndarray]:
        q, z = np.empty(8), np.empty(4)
        self._read_qz(d.qpos, d.qvel, self._par, gear_wheels, q, z)
        return q, z

    def read_q(self, d: mujoco.MjData) -> np.ndarray:
        """Configuration q (8,) of ``d``."""
        return self._read(d, False)[0]

    def q_feedback(self, d: mujoco.MjData, arm_feedback: str) -> np.ndarray:
        """The controller's q (8,): θ2, θ3 read where ``arm_feedback`` says."""
        return self._read(d, arm_feedback == "gear_wheels")[0]

    def read_zeta(self, d: mujoco.MjData) -> np.ndarray:
        """ζ (4,) of ``d``."""
        return self._read(d, False)[1]

    def read_q_zeta(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(q, ζ) of ``d`` in one call."""
        return self._read(d, False)
