""":class:`.mujoco.slip.SlipMeter`'s compiled twin, measured by
:func:`.contact_kernels.measure_slip` (the compiled path, :mod:`.step_kernels`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nhmm.plants.mujoco.compiled import contact_kernels as ck
from nhmm.plants.mujoco.divergence import UNSTABLE
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.rolling import Contacts
from nhmm.plants.mujoco.slip import SlipMeter

UNSTABLE_IDX = np.array(UNSTABLE, dtype=np.int64)


class CompiledSlipMeter:
    """:class:`.mujoco.slip.SlipMeter` measured by :func:`.kernels.measure_slip` (the same
    ``summary()``, ``last`` and ``rows``; the accumulators live in one array).
    """

    def __init__(self, n: ModelIndex, elliptic: bool, warn: np.ndarray, acc: np.ndarray) -> None:
        self.n, self.elliptic, self.k = n, elliptic, ck
        self.acc = acc
        """The accumulators (``contact_kernels.S_*``); the plant's compiled path owns them
        (the native path writes them in place), a new meter starts them at zero."""
        self.acc[:] = 0.0
        self.part = n.part.astype(np.int64)
        self.chassis = n.chassis if n.has_platform else 0
        self._ref = SlipMeter(n, elliptic)  # its rows() for the governor's limits
        self.warn = warn
        """The plant's ``d.warning.number`` (a view: MuJoCo's counts as they grow)."""

    def measure(self, d: mujoco.MjData, c: Contacts | None = None) -> tuple[int, float]:
        """Accumulate the step just taken; returns (MuJoCo's diverged-state warnings so
        far, cos of the chassis' tilt) for the plant's checks.
        """
        con = d.contact
        return self.k.measure_slip(
            d.ncon, con.geom, con.efc_address, con.dim, con.friction, con.frame, self.part,
            d.efc_vel, d.efc_force, d.efc_pos, d.ne, d.xmat.reshape(-1), self.chassis,
            self.elliptic, self.acc, self.warn, UNSTABLE_IDX,
        )  # fmt: skip

    def rows(
        self, d: mujoco.MjData, c: Contacts
    ) -> list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
        """The contact rows of ``d`` (:meth:`.mujoco.slip.SlipMeter.rows`)."""
        return self._ref.rows(d, c)

    def _rms(self, i: int) -> float:
        n = self.acc[i + 2]
        return float((self.acc[i + 1] / n) ** 0.5) if n else 0.0

    def summary(self) -> dict[str, float]:
        """The slip metrics since the meter was made (:meth:`.mujoco.slip.SlipMeter.summary`)."""
        k, a = self.k, self.acc
        return {
            "platform_lateral_max_mps": float(a[k.S_LAT_MAX]),
            "platform_lateral_rms_mps": self._rms(k.S_LAT_MAX),
            "platform_longitudinal_max_mps": float(a[k.S_LON_MAX]),
            "platform_longitudinal_rms_mps": self._rms(k.S_LON_MAX),
            "gear_tangential_max_mps": float(a[k.S_GEAR_MAX]),
            "gear_tangential_rms_mps": self._rms(k.S_GEAR_MAX),
            "constraint_residual_max": float(a[k.S_RES_MAX]),
            "wheel_friction_use_max": float(a[k.S_WUSE_MAX]),
            "gear_friction_use_max": float(a[k.S_GUSE_MAX]),
            "train_deflection_max_rad": float(a[k.S_DEFL_MAX]),
        }

    @property
    def last(self) -> dict[str, float]:
        """The latest step's values, keyed as :attr:`.mujoco.slip.SlipMeter.last`."""
        return slip_last(self.acc[ck.L_LAT :])


LAST_LEN = ck.S_LEN - ck.L_LAT
"""The accumulators' tail that holds a step's values and what was seen (``L_*``, ``S_SEEN``)."""


def slip_last(tail: np.ndarray) -> dict[str, float]:
    """:attr:`.mujoco.slip.SlipMeter.last` from the tail ``acc[L_LAT:]`` of the accumulators (the
    keys in the order the reference meter makes them).
    """
    a = {name: float(tail[i - ck.L_LAT]) for i, name in _LAST}
    seen = int(tail[ck.S_SEEN - ck.L_LAT])
    out: dict[str, float] = {}
    if seen & 4:
        out["train_deflection_rad"] = a["train_deflection_rad"]
    if seen & 1:
        out["platform_lateral_mps"] = a["platform_lateral_mps"]
        out["platform_longitudinal_mps"] = a["platform_longitudinal_mps"]
        if seen & 8:
            out["wheel_friction_use"] = a["wheel_friction_use"]
    if seen & 2:
        out["gear_tangential_mps"] = a["gear_tangential_mps"]
        if seen & 8:
            out["gear_friction_use"] = a["gear_friction_use"]
    if seen & 16:
        out["constraint_residual"] = a["constraint_residual"]
    return out


_LAST = (
    (ck.L_LAT, "platform_lateral_mps"),
    (ck.L_LON, "platform_longitudinal_mps"),
    (ck.L_GEAR, "gear_tangential_mps"),
    (ck.L_RES, "constraint_residual"),
    (ck.L_WUSE, "wheel_friction_use"),
    (ck.L_GUSE, "gear_friction_use"),
    (ck.L_DEFL, "train_deflection_rad"),
)
