"""Rolling contacts: the contacts of a step, and the J̇q̇ term MuJoCo omits in their rows."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class Contacts:
    """The current contacts' geoms, efc addresses, usable mask and frames (read once a step)."""

    geom: np.ndarray
    adr: np.ndarray
    ok: np.ndarray
    frame: np.ndarray

    @classmethod
    def of(cls, d: mujoco.MjData) -> Contacts:
        """The contacts of ``d`` (after mj_step1 or mj_forward)."""
        ncon = d.ncon
        con = d.contact
        adr = con.efc_address[:ncon]
        return cls(con.geom[:ncon], adr, (con.dim[:ncon] >= 3) & (adr >= 0), con.frame[:ncon])


def rolling_geoms(m: mujoco.MjModel, rolling_bodies: set[int]) -> np.ndarray:
    """Per geom: whether it belongs to a rolling body (its contacts are compensated)."""
    on_body = np.zeros(m.nbody, dtype=bool)
    on_body[list(rolling_bodies)] = True
    return on_body[m.geom_bodyid]


class RollingCompensator:
    r"""Add the J̇q̇ term that MuJoCo omits for contacts to the friction rows' reference.

    A rolling contact's tangential rows impose c = J_t q̇ = 0. MuJoCo solves
    J_t q̈ = a_ref with a_ref from J_t q̇ alone, i.e. it drops J̇_t q̇ (the
    centripetal and moving-contact terms): a wheel in a turn then creeps
    sideways by about a_c · timeconst. We restore it as

    .. math:: \dot J_t \dot q \approx (J_t^{(k)} - J_t^{(k-1)})\, \dot q^{(k)} / h,

    the change of each contact's tangential Jacobian rows since the last
    physics step, and subtract it from ``efc_aref`` (between ``mj_step1`` and
    ``mj_step2``). This covers the moving contact point, the rotating contact
    frame and both bodies' motion in one matrix product, with no per-contact
    Python loop. A contact set that changed since the last step (a contact
    made or lost) is skipped for that step.
    """

    def __init__(self, m: mujoco.MjModel, rolling_bodies: set[int]) -> None:
        self.mask = rolling_geoms(m, rolling_bodies)
        self.sparse = bool(mujoco.mj_isSparse(m))
        self.reset()

    def reset(self) -> None:
        """Forget the last step's rows (the next step starts without a J̇q̇ term)."""
        self._layout: tuple[bytes, bytes] | None = None
        self._rows = np.zeros(0, dtype=int)
        self._key: bytes | None = None
        self._J: np.ndarray | None = None

    def rows(self, c: Contacts) -> tuple[np.ndarray, np.ndarray]:
        """(efc rows of the rolling contacts' tangential directions, their contact geoms)."""
        sel = (self.mask[c.geom[:, 0]] | self.mask[c.geom[:, 1]]) & c.ok
        a = c.adr[sel]
        return np.column_stack((a + 1, a + 2)).ravel(), c.geom[sel]

    def jacobian_rows(self, m: mujoco.MjModel, d: mujoco.MjData, rows: np.ndarray) -> np.ndarray:
        """Rows ``rows`` of the constraint Jacobian, dense, shape (len(rows), nv)."""
        if not self.sparse:
            return d.efc_J.reshape(d.nefc, m.nv)[rows]
        dense = np.zeros((d.nefc, m.nv))
        mujoco.mju_sparse2dense(dense, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind)
        return dense[rows]

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData, c: Contacts | None = None) -> None:
        """Restore the J̇q̇ term of the rolling contacts in ``aref`` (after mj_step1)."""
        c = Contacts.of(d) if c is None else c
        layout = (c.geom.tobytes(), c.adr.tobytes())
        if layout != self._layout:  # contacts made or lost, or the efc rows moved
            rows, geoms = self.rows(c)
            self._layout, self._rows = layout, rows
            key = geoms.tobytes()
            if key != self._key:  # another contact set: no previous Jacobian to difference
                self._key, self._J = key, None
        rows = self._rows
        J = self.jacobian_rows(m, d, rows)
        if self._J is not None:
            d.efc_aref[rows] -= (J - self._J) @ d.qvel * (1.0 / m.opt.timestep)
        self._J = J
