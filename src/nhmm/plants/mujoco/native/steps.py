"""The native path: whole control steps of one robot or a batch in one compiled call.

:class:`NativeSteps` gathers, for each robot, the raw addresses of its ``MjModel``,
``MjData`` and the workspace arrays of its :class:`.compiled.step_kernels.StepKernels`
into one table and calls :func:`.kernels.control_steps` on rows of it (:mod:`.capi` gives the
layout). It serves a control step of the exact linearization with a compiled law, exact
sensing and no governor (``StepKernels.fused``); the rest keeps the per-step paths. The
kernels repeat the per-step compiled path's calls in the same order, so trajectories are
bit-identical to it (``tests/test_compiled.py``).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from nhmm.compiled import load
from nhmm.errors import SimulationError
from nhmm.plants.mujoco.divergence import UNSTABLE, check_upright, stop_diverged
from nhmm.plants.mujoco.native import capi
from nhmm.plants.mujoco.native import layout as L

if TYPE_CHECKING:
    from types import ModuleType

    from nhmm.control.base import RobotController
    from nhmm.plants.mujoco.plant import MujocoPlant

KERNELS = "nhmm.plants.mujoco.native.loop"
_WARNED: list[bool] = []


def _addr(a: np.ndarray, dtype: type) -> int:
    if a.dtype != np.dtype(dtype) or not a.flags.c_contiguous:
        raise TypeError(f"native path: a workspace array is {a.dtype}, not contiguous {dtype}")
    return int(a.ctypes.data)


class NativeSteps:
    """Control steps of B robots through :mod:`.kernels` (module doc).

    Build with :meth:`of`, which returns None where the native path cannot load."""

    ONE = np.zeros(1, dtype=np.int64)
    """The ids of a single robot's table."""

    def __init__(self, plants: list[MujocoPlant], lay: capi.Layout, k: ModuleType) -> None:
        self.k = k
        self.N_UNSTABLE0 = L.N_UNSTABLE0
        self.plants = plants
        self.o = capi.offsets_array(lay).astype(np.uint64)
        m0 = plants[0].model
        fast0 = plants[0].step_kernels
        assert fast0 is not None
        sizes = (m0.nq, m0.nv, m0.nu, m0.nbody, m0.ngeom, len(fast0.act), fast0.cap)
        self.nd = np.array([*sizes, int(mujoco.mjtWarning.mjNWARNING)], dtype=np.int64)
        step, number = lay.warning_size, lay.warning_number
        self.unstable = np.array([(w * step + number) // 4 for w in UNSTABLE], dtype=np.int64)
        b = len(plants)
        self.table = np.zeros((b, L.T_LEN), dtype=np.uint64)
        self.ints = np.zeros((b, L.N_LEN), dtype=np.int64)
        self.nums = np.zeros((b, L.S_LEN))
        self.status = np.zeros(b, dtype=np.int64)
        self.t0s = np.zeros(b)
        for i, p in enumerate(plants):
            self._fill(i, p)

    @classmethod
    def of(cls, plants: list[MujocoPlant]) -> NativeSteps | None:
        """The native steps of these plants (each already ``fused`` for its controller, all
        of one model structure), or None where the layout or the kernels cannot load."""
        lay = capi.layout()
        k = load(KERNELS)
        if lay is None or k is None:
            if lay is None and not _WARNED:
                _WARNED.append(True)
                warnings.warn(
                    f"nhmm: the native path is unavailable ({'; '.join(capi.WHY_NOT)}); the "
                    "mujoco plant runs its per-step kernels instead (about 1.4x raw mj_step "
                    "rather than 1.1x)",
                    RuntimeWarning,
                    stacklevel=2,
                )
            return None
        return cls(plants, lay, k)

    def _fill(self, i: int, p: MujocoPlant) -> None:
        f = p.step_kernels
        assert f is not None
        m0 = self.plants[0].model
        shape = (p.model.nq, p.model.nv, p.model.nu, p.model.nbody, p.model.ngeom)
        if shape != (m0.nq, m0.nv, m0.nu, m0.nbody, m0.ngeom):
            raise ValueError("native path: a batch's robots must share one model structure")
        row = self.table[i]
        row[L.T_M], row[L.T_D] = p.model._address, p.data._address
        f64 = {
            L.T_FP: f.fp, L.T_G: f.G, L.T_GDZ: f.gdz, L.T_R: f.R, L.T_MM: f.M, L.T_Q: f.q,
            L.T_Z: f.z, L.T_QS: f.Q, L.T_BS: f.Bs, L.T_CD: f.CD, L.T_TMP: f.tmp,
            L.T_RHS: f.rhs, L.T_TAU: f.tau, L.T_ZR: f.zr, L.T_ZRD: f.zrd, L.T_B: f.B,
            L.T_PP: f.pp, L.T_PA: f.pa, L.T_PREVJ: f.prevJ, L.T_ACC: f.acc,
        }  # fmt: skip
        i64 = {
            L.T_IP: f.ip, L.T_ACT: f.act, L.T_MOTORS: f.motors, L.T_LAW: f.law_i,
            L.T_PART: f.part, L.T_STATE: f.state_i, L.T_UNSTABLE: self.unstable,
        }  # fmt: skip
        i32 = {L.T_ROWS: f.rows, L.T_KEY: f.key, L.T_PKEY: f.prev_key}
        for slots, dtype in ((f64, np.float64), (i64, np.int64), (i32, np.int32)):
            for slot, a in slots.items():
                row[slot] = _addr(a, dtype)
        row[L.T_MASK] = _addr(f.geom_mask, np.bool_)
        n = self.ints[i]
        n[L.N_COMPENSATE] = p.compensate
        n[L.N_CHASSIS] = p.index.chassis if p.index.has_platform else 0
        n[L.N_ELLIPTIC] = p.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        n[L.N_UNSTABLE0] = p.unstable
        n[L.N_PP], n[L.N_PA] = len(f.pp), len(f.pa)
        n[L.N_PLATFORM] = p.index.has_platform
        n[L.N_NUNSTABLE] = len(self.unstable)
        assert p.dynamic is not None
        self.nums[i, L.S_KM] = p.dynamic.Km
        self.nums[i, L.S_INV_H] = f.inv_h

    def step(self, ids: np.ndarray, k: int) -> None:
        """One control step of k physics steps for the robots ``ids`` (their statuses in
        :attr:`status`)."""
        self.k.control_steps(
            ids, self.o, self.table, self.ints, self.nums, self.nd, k, self.status, self.t0s
        )

    def run(
        self,
        ids: np.ndarray,
        k_sub: int,
        until: np.ndarray,
        log_every: int,
        logs: tuple[np.ndarray, ...],
        rec: tuple[int, np.ndarray, np.ndarray],
        arm: np.ndarray,
        done: np.ndarray,
        logged: np.ndarray,
    ) -> None:
        """Run the robots ``ids`` on to control step ``until[b]``, logging into ``logs`` =
        (t, q, ζ, ζr, ζ̇r, τ), each (rows, B, ...), and every ``rec[0]``-th row the qpos and
        slip sample into ``rec[1:]`` (:func:`.loop.run_robots`)."""
        self.k.run_robots(
            ids, self.o, self.table, self.ints, self.nums, self.nd, k_sub, until, log_every,
            logs, rec, arm, self.status, self.t0s, done, logged,
        )  # fmt: skip

    def fail(self, i: int, plant: MujocoPlant, controller: RobotController) -> None:
        """Raise the error of robot i's status (the reference code's own, where it has one)."""
        k, code, d = self.k, int(self.status[i]), plant.data
        if code == k.DIVERGED:
            stop_diverged(d, float(self.t0s[i]), plant.unstable)
        if code == k.TIPPED:
            check_upright(d, plant.index.chassis)
        f = plant.step_kernels
        assert f is not None
        if code == k.CHART:  # the reference law raises the chart's error, naming the values
            controller.reference(float(d.time), f.q.copy(), f.z.copy())
        if code == k.LOG_CHART:  # the same, at a logged instant
            controller.reference(float(d.time), plant.q_feedback, plant.zeta)
        if code == k.CONTACTS:
            raise SimulationError(
                f"{d.ncon} contacts: more than the compiled path holds ({f.cap}); run with "
                "NHMM_COMPILED=0 for the reference path"
            )
        raise np.linalg.LinAlgError("the exact-linearization torque is singular or not finite")
