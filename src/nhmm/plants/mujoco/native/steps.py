"""The native path: whole control steps of one robot or a batch in one compiled call.

:class:`NativeSteps` gathers, for each robot, the raw addresses of its ``MjModel``,
``MjData`` and the workspace arrays of its :class:`.compiled.step_kernels.StepKernels`
into one table and calls :func:`.kernels.control_steps` on rows of it (:mod:`.capi` gives the
layout). It serves a control step of the exact linearization with a compiled law and exact
sensing (``StepKernels.fused``), governed or not (a governor's cruise, :mod:`.cruise`);
the rest keeps the per-step paths. The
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
from nhmm.plants.mujoco.compiled.arguments import PARAMS, SLIP
from nhmm.plants.mujoco.divergence import UNSTABLE, check_upright, stop_diverged
from nhmm.plants.mujoco.native import capi
from nhmm.plants.mujoco.native.layout import ROBOT, ROBOT_ARRAYS
from nhmm.plants.mujoco.native.layout import SIZES as ROBOT_SIZES
from nhmm.plants.mujoco.stepper import StepPlant

if TYPE_CHECKING:
    from types import ModuleType

    from nhmm.control.base import RobotController

KERNELS = "nhmm.plants.mujoco.native.loop"
_WARNED: list[bool] = []


def _addr(a: np.ndarray, dtype: np.dtype) -> int:
    """The address of array ``a``, checked to be contiguous of ``dtype``."""
    if a.dtype != dtype or not a.flags.c_contiguous:
        raise TypeError(f"native path: a workspace array is {a.dtype}, not contiguous {dtype}")
    return int(a.ctypes.data)


class NativeSteps:
    """Control steps of B robots through :mod:`.kernels` (module doc).

    Build with :meth:`of`, which returns None where the native path cannot load.
    """

    ONE = np.zeros(1, dtype=np.int64)
    """The ids of a single robot's table."""

    def __init__(self, plants: list[StepPlant], lay: capi.Layout, k: ModuleType) -> None:
        self.k = k
        self.plants = plants
        self.layout = capi.offsets_array(lay)
        """MuJoCo's layout (:data:`.layout.LAYOUT`, shape (1,))."""
        m0 = plants[0].model
        fast0 = plants[0].step_kernels
        assert fast0 is not None
        self.sizes = np.zeros(1, dtype=ROBOT_SIZES)
        """The model's sizes (:data:`.layout.SIZES`, shape (1,))."""
        s = self.sizes[0]
        s["nq"], s["nv"], s["nu"], s["nbody"], s["ngeom"] = m0.nq, m0.nv, m0.nu, m0.nbody, m0.ngeom
        s["ka"], s["cap"] = len(fast0.motors.act), fast0.cap
        s["nwarn"] = int(mujoco.mjtWarning.mjNWARNING)
        step, number = lay.warning_size, lay.warning_number
        self.unstable = np.array([(w * step + number) // 4 for w in UNSTABLE], dtype=np.int64)
        b = len(plants)
        self.robots = np.zeros(b, dtype=ROBOT)
        """One record per robot (:data:`.layout.ROBOT`)."""
        self.status = np.zeros(b, dtype=np.int64)
        self.t0s = np.zeros(b)
        self.gov_logs: list[np.ndarray] = [np.zeros((1, 3))] * b
        """Each governed robot's logged (λ, s, λ̇), shape (rows, 3) (:meth:`govern_into`)."""
        for i, p in enumerate(plants):
            self._fill(i, p)

    @classmethod
    def of(cls, plants: list[StepPlant]) -> NativeSteps | None:
        """The native steps of these plants (each already ``fused`` for its controller, all
        of one model structure), or None where the layout or the kernels cannot load.
        """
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

    def _fill(self, i: int, p: StepPlant) -> None:
        f = p.step_kernels
        assert f is not None and f.laws is not None and p.dynamic is not None
        m0 = self.plants[0].model
        shape = (p.model.nq, p.model.nv, p.model.nu, p.model.nbody, p.model.ngeom)
        if shape != (m0.nq, m0.nv, m0.nu, m0.nbody, m0.ngeom):
            raise ValueError("native path: a batch's robots must share one model structure")
        r = self.robots[i]
        r["m"], r["d"], r["par"] = p.model._address, p.data._address, _addr(f.par, PARAMS)
        r["acc"] = _addr(f.acc, SLIP)
        arrays = {
            **f.ws._asdict(), **f.motors._asdict(), "law_kinds": f.laws.kinds,
            "law_platform": f.laws.platform, "law_arm": f.laws.arm, "mask": f.geom_mask,
            "part": f.part, "state": f.state_i, "rows": f.rows, "key": f.key,
            "prev_key": f.prev_key, "prevJ": f.prevJ, "unstable": self.unstable,
            "gov": f.gov_state,
        }  # fmt: skip
        for dtype, names in ROBOT_ARRAYS:
            for name in names:
                r[name] = _addr(arrays[name], np.dtype(dtype))
        r["compensate"], r["has_platform"] = p.compensate, p.index.has_platform
        r["governed"], r["replans"] = f.governed, f.replans
        self.gov_logs[i] = np.zeros((1, 3))  # a governed robot's run sets its log
        r["gov_log"] = _addr(self.gov_logs[i], np.dtype("f8"))
        r["elliptic"] = p.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        r["chassis"] = p.index.chassis if p.index.has_platform else 0
        r["unstable0"], r["n_unstable"] = p.unstable, len(self.unstable)
        r["n_law_platform"], r["n_law_arm"] = len(f.laws.platform), len(f.laws.arm)
        r["km"], r["inv_h"] = p.dynamic.Km, f.inv_h

    def govern_into(self, i: int, log: np.ndarray) -> None:
        """Robot i's logged rows of (λ, s, λ̇) go to ``log`` (rows, 3) (kept alive here)."""
        self.gov_logs[i] = log
        self.robots[i]["gov_log"] = _addr(log, np.dtype("f8"))

    def restart(self, i: int, unstable: int) -> None:
        """Robot i starts afresh with MuJoCo's ``unstable`` diverged-state warnings (its
        plant's :attr:`~.plant.MujocoPlant.unstable`: a step that adds one stops it).
        """
        self.robots[i]["unstable0"] = unstable

    def step(self, ids: np.ndarray, k: int) -> None:
        """One control step of k physics steps for the robots ``ids`` (their statuses in
        :attr:`status`).
        """
        self.k.control_steps(ids, self.layout, self.robots, self.sizes, k, self.status, self.t0s)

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
        slip sample into ``rec[1:]`` (:func:`.loop.run_robots`).
        """
        self.k.run_robots(
            ids, self.layout, self.robots, self.sizes, k_sub, until, log_every,
            logs, rec, arm, self.status, self.t0s, done, logged,
        )  # fmt: skip

    def fail(self, i: int, plant: StepPlant, controller: RobotController) -> None:
        """Raise the error of robot i's status (the reference code's own, where it has one)."""
        k, code, d = self.k, int(self.status[i]), plant.data
        if code == k.DIVERGED:
            stop_diverged(d, float(self.t0s[i]), plant.unstable)
        if code == k.TIPPED:
            check_upright(d, plant.index.chassis)
        f = plant.step_kernels
        assert f is not None
        if code == k.CHART:  # the reference law raises the chart's error, naming the values
            controller.reference(float(d.time), f.ws.q.copy(), f.ws.z.copy())
        if code == k.LOG_CHART:  # the same, at a logged instant
            controller.reference(float(d.time), plant.q_feedback, plant.zeta)
        if code == k.CONTACTS:
            raise SimulationError(
                f"{d.ncon} contacts: more than the compiled path holds ({f.cap}); run with "
                "NHMM_COMPILED=0 for the reference path"
            )
        raise np.linalg.LinAlgError("the exact-linearization torque is singular or not finite")
