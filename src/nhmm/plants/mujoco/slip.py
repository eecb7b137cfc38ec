"""What the rolling constraints do in a run: slip, friction-cone use, train deflection.

Nothing in the mujoco plant assumes rolling; this meter measures how well the
contacts enforce it, once per control step (the first physics step of it), from
the solved constraint rows. Contact rows are cached while the contact set and
its efc layout hold.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from nhmm.plants.mujoco.index import GEAR, WHEEL, ModelIndex
from nhmm.plants.mujoco.rolling import Contacts

_ROW3 = np.array([0, 1, 2])


@dataclass
class SlipStats:
    """Running max and RMS of a slip signal."""

    max_abs: float = 0.0
    sum_sq: float = 0.0
    n: int = 0

    def add(self, values: np.ndarray) -> float:
        """Add a step's values; returns their largest magnitude (0 for none)."""
        vals = values.tolist()  # a handful of numbers: plain floats beat numpy reductions
        if not vals:
            return 0.0
        peak = max(abs(v) for v in vals)
        self.max_abs = max(self.max_abs, peak)
        self.sum_sq += sum(v * v for v in vals)
        self.n += len(vals)
        return peak

    @property
    def rms(self) -> float:
        """Root mean square of the samples (0 without any)."""
        return (self.sum_sq / self.n) ** 0.5 if self.n else 0.0


@dataclass
class SlipMeter:
    """Slip metrics accumulated over a run (SI units), measured from a step's solved
    constraint rows (:meth:`measure`).

    Args:
        n: The model's named indices.
        elliptic: Whether the model uses elliptic friction cones (then a contact's three
            rows are its normal and two tangential directions, and cone use is measured).
    """

    n: ModelIndex
    elliptic: bool

    lateral: SlipStats = field(default_factory=SlipStats)
    longitudinal: SlipStats = field(default_factory=SlipStats)
    gear: SlipStats = field(default_factory=SlipStats)
    residual_max: float = 0.0
    wheel_friction_use_max: float = 0.0
    """max over steps and wheel contacts of |f_t| / (μ f_n): 1 means the wheel slides."""
    gear_friction_use_max: float = 0.0
    """The same over the ball-on-wheel gear contacts."""
    train_deflection_max: float = 0.0
    """max |violation| of the gear-train joint equalities [rad] (their compliance)."""
    last: dict[str, float] = field(default_factory=dict)
    """The latest step's values (max over wheels / contacts), for recordings."""

    _key: tuple[bytes, bytes] | None = field(default=None, repr=False)
    _rows: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = field(
        default_factory=list, repr=False
    )

    def summary(self) -> dict[str, float]:
        """The slip metrics since the meter was made: maxima and RMS by kind."""
        return {
            "platform_lateral_max_mps": self.lateral.max_abs,
            "platform_lateral_rms_mps": self.lateral.rms,
            "platform_longitudinal_max_mps": self.longitudinal.max_abs,
            "platform_longitudinal_rms_mps": self.longitudinal.rms,
            "gear_tangential_max_mps": self.gear.max_abs,
            "gear_tangential_rms_mps": self.gear.rms,
            "constraint_residual_max": self.residual_max,
            "wheel_friction_use_max": self.wheel_friction_use_max,
            "gear_friction_use_max": self.gear_friction_use_max,
            "train_deflection_max_rad": self.train_deflection_max,
        }

    def measure(self, d: mujoco.MjData, c: Contacts) -> None:
        """Accumulate the slip metrics of the step just taken (call after mj_step2).

        Velocities are ``efc_vel`` = J q̇ at the start of the step (mj_step2 leaves it),
        forces ``efc_force`` as the step solved them. With elliptic cones (the models'
        choice) a contact's three rows are its normal and two tangential directions, for
        both. Per wheel: lateral and longitudinal slip of the floor contact and its
        friction-cone use |f_t| / (μ f_n) (1: it slides); per gear contact: tangential
        slip and cone use; the gear trains' deflection (equality violation, rad); and the
        constraint residual ‖J q̇‖ over all equality and rolling-contact rows.
        """
        n, slip = self.n, self
        last = slip.last
        vel, force = d.efc_vel, d.efc_force
        ne = d.ne
        res_sq = 0.0
        if ne:
            e = vel[:ne]
            res_sq = float(e @ e)
            dev = float(np.abs(d.efc_pos[:ne]).max())
            slip.train_deflection_max = max(slip.train_deflection_max, dev)
            last["train_deflection_rad"] = dev
        for label, sel, rows3, mu in self.rows(d, c):
            v3 = vel[rows3]
            res_sq += float(np.vdot(v3, v3))
            if label == WHEEL:
                fr = c.frame[sel]
                # tangential slip velocity in world coordinates, then along the chassis axes
                vt = v3[:, 1, None] * fr[:, 3:6] + v3[:, 2, None] * fr[:, 6:9]
                R = d.xmat[n.chassis]
                last["platform_lateral_mps"] = slip.lateral.add(vt @ R[1::3])
                last["platform_longitudinal_mps"] = slip.longitudinal.add(vt @ R[0::3])
            else:
                last["gear_tangential_mps"] = slip.gear.add(np.hypot(v3[:, 1], v3[:, 2]))
            if self.elliptic:
                f3 = force[rows3]
                use = float(
                    (np.hypot(f3[:, 1], f3[:, 2]) / np.maximum(mu * f3[:, 0], 1e-300)).max()
                )
                if label == WHEEL:
                    last["wheel_friction_use"] = use
                    slip.wheel_friction_use_max = max(slip.wheel_friction_use_max, use)
                else:
                    last["gear_friction_use"] = use
                    slip.gear_friction_use_max = max(slip.gear_friction_use_max, use)
        res = res_sq**0.5
        slip.residual_max = max(slip.residual_max, res)
        last["constraint_residual"] = res

    def rows(
        self, d: mujoco.MjData, c: Contacts
    ) -> list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
        """(label, contact indices, efc rows (k, 3), friction μ) of the wheel and the gear
        contacts; rebuilt only when the contact set or its efc layout changed.
        """
        key = (c.geom.tobytes(), c.adr.tobytes())
        if key != self._key:
            part = np.where(c.ok, self.n.part[c.geom].max(axis=1), 0)
            self._rows = [
                (label, sel, c.adr[sel][:, None] + _ROW3, d.contact.friction[sel, 0])
                for label in (WHEEL, GEAR)
                if (sel := np.flatnonzero(part == label)).size
            ]
            self._key = key
        return self._rows
