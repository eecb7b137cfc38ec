""":class:`.mujoco.slip.SlipMeter`'s compiled twin, measured by
:func:`.contact_kernels.measure_slip` (the compiled path, :mod:`.step_kernels`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nhmm.plants.mujoco.compiled import arguments as arg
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
        """The accumulators (a :data:`.arguments.SLIP` record, shape (1,)); the plant's
        compiled path owns them (the native path writes them in place), a new meter starts
        them at zero."""
        self.acc[0] = 0.0
        self.part = n.part.astype(np.int64)
        self.chassis = n.chassis if n.has_platform else 0
        # a plain tuple crosses numba's dispatcher faster than a named one (.arguments)
        self._setup = tuple(arg.SlipSetup(self.part, self.chassis, elliptic, UNSTABLE_IDX))
        self._ref = SlipMeter(n, elliptic)  # its rows() for the governor's limits
        self.warn = warn
        """The plant's ``d.warning.number`` (a view: MuJoCo's counts as they grow)."""

    def measure(self, d: mujoco.MjData, c: Contacts | None = None) -> tuple[int, float]:
        """Accumulate the step just taken; returns (MuJoCo's diverged-state warnings so
        far, cos of the chassis' tilt) for the plant's checks.
        """
        con = d.contact
        return self.k.measure_slip(
            (d.ncon, con.geom, con.efc_address, con.dim, con.friction, con.frame),
            (d.efc_vel, d.efc_force, d.efc_pos, d.ne),
            d.xmat.reshape(-1),
            self.warn,
            self._setup,
            self.acc,
        )

    def rows(
        self, d: mujoco.MjData, c: Contacts
    ) -> list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
        """The contact rows of ``d`` (:meth:`.mujoco.slip.SlipMeter.rows`)."""
        return self._ref.rows(d, c)

    def _rms(self, slip: str) -> float:
        a = self.acc[0]
        n = a[f"{slip}_n"]
        return float((a[f"{slip}_sq"] / n) ** 0.5) if n else 0.0

    def summary(self) -> dict[str, float]:
        """The slip metrics since the meter was made (:meth:`.mujoco.slip.SlipMeter.summary`)."""
        a = self.acc[0]
        return {
            "platform_lateral_max_mps": float(a["lat_max"]),
            "platform_lateral_rms_mps": self._rms("lat"),
            "platform_longitudinal_max_mps": float(a["lon_max"]),
            "platform_longitudinal_rms_mps": self._rms("lon"),
            "gear_tangential_max_mps": float(a["gear_max"]),
            "gear_tangential_rms_mps": self._rms("gear"),
            "constraint_residual_max": float(a["res_max"]),
            "wheel_friction_use_max": float(a["wuse_max"]),
            "gear_friction_use_max": float(a["guse_max"]),
            "train_deflection_max_rad": float(a["defl_max"]),
        }

    @property
    def last(self) -> dict[str, float]:
        """The latest step's values, keyed as :attr:`.mujoco.slip.SlipMeter.last`."""
        return slip_last(self.acc.view(np.float64)[arg.LAST_FROM :])


LAST_LEN = arg.SLIP_LEN - arg.LAST_FROM
"""The accumulators' tail, as floats, that holds a step's values and what was seen
(:data:`.arguments.LAST`, then ``seen``)."""


def slip_last(tail: np.ndarray) -> dict[str, float]:
    """:attr:`.mujoco.slip.SlipMeter.last` from the tail of the accumulators as floats.

    ``tail`` is :data:`LAST_LEN` floats from :data:`.arguments.LAST_FROM` on (the keys
    come in the order the reference meter makes them).
    """
    a = {name: float(tail[arg.LAST.index(field)]) for field, name in _LAST}
    seen = int(tail[len(arg.LAST)])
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
    ("last_lat", "platform_lateral_mps"),
    ("last_lon", "platform_longitudinal_mps"),
    ("last_gear", "gear_tangential_mps"),
    ("last_res", "constraint_residual"),
    ("last_wuse", "wheel_friction_use"),
    ("last_guse", "gear_friction_use"),
    ("last_defl", "train_deflection_rad"),
)
