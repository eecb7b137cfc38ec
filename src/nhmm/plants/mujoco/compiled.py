"""The mujoco plant's compiled path: numba kernels (:mod:`.kernels`) over MuJoCo's arrays.

:func:`kernels` loads them once (:mod:`nhmm.compiled`: where numba cannot load, a warning
and the reference path). The reference is the NumPy code of :mod:`.rolling`, :mod:`.slip`,
:mod:`.configuration`, :mod:`.admissible` and :mod:`nhmm.control.dynamic`, which the
compiled path is tested against (``tests/test_compiled.py``).

:class:`StepKernels` binds the kernels to one plant: its packed indices, its scratch
arrays, the compensator's memory of the last step's rows. :class:`CompiledSlipMeter` is
:class:`.slip.SlipMeter`'s compiled twin (the same ``summary``, ``last`` and ``rows``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import ModuleType
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from nhmm.compiled import load
from nhmm.control.base import RobotController
from nhmm.control.dynamic import Starred
from nhmm.plants.mujoco.compiled_slip import UNSTABLE_IDX, CompiledSlipMeter
from nhmm.plants.mujoco.configuration import Configuration
from nhmm.plants.mujoco.divergence import TIP_OVER_RAD, check_upright, diverged
from nhmm.plants.mujoco.index import ModelIndex

if TYPE_CHECKING:
    from nhmm.plants.mujoco.plant import MujocoPlant

KERNELS = "nhmm.plants.mujoco.kernels"
COS_TIP = math.cos(TIP_OVER_RAD)


def kernels(choice: bool | None = None) -> ModuleType | None:
    """The plant's kernel module, or None for the reference path (:func:`nhmm.compiled.load`)."""
    return load(KERNELS, choice)


class StepKernels:
    """The compiled path of one :class:`MujocoPlant` (module doc)."""

    def __init__(self, plant: MujocoPlant, k: ModuleType) -> None:
        self.k = k
        m, n = plant.model, plant.n
        self.model, self.n = m, n
        self.inv_h = 1.0 / m.opt.timestep
        self.mask = np.zeros(m.nbody, dtype=np.bool_)
        self.mask[list(n.rolling_bodies)] = True
        self.geom_mask = self.mask[m.geom_bodyid].copy()
        self.ip, self.fp = pack(n, plant)
        nv = m.nv
        self.q = np.zeros(8)
        self.z = np.zeros(4)
        self.G = np.zeros((nv, 4))
        self.gdz = np.zeros(nv)
        self.R = np.zeros((2, 3, 3))
        self.M = np.zeros((nv, nv))
        self.act = np.array(plant.active, dtype=np.int64)
        ka = len(self.act)
        self.B = np.ascontiguousarray(plant.B)
        self.Q = np.zeros((ka, ka))
        self.Bs = np.zeros((ka, self.B.shape[1]))
        self.CD = np.zeros(ka)
        self.tmp = np.zeros((ka, nv))
        self.tau = np.zeros(ka)
        self.rhs = np.zeros(ka)
        self.motors = np.array(plant.motors.actuators, dtype=np.int64)
        self.zr = np.zeros(4)
        self.zrd = np.zeros(4)
        d = plant.data
        self.warn = d.warning.number  # a view: MuJoCo's counts as they grow
        # views of the data's fixed arrays (not the per-step arena), taken once
        self.qpos, self.qvel, self.ctrl = d.qpos, d.qvel, d.ctrl
        self.xmat = d.xmat.reshape(-1)
        self.bias, self.passive = d.qfrc_bias, d.qfrc_passive
        self._fused_for: RobotController | None = None
        self._fused = False
        self._grow(16)
        self.reset()

    def _grow(self, ncon: int) -> None:
        self.cap = ncon
        self.rows = np.zeros(2 * ncon, dtype=np.int32)
        self.key = np.zeros(2 * ncon, dtype=np.int32)
        self.prev_key = np.zeros(2 * ncon, dtype=np.int32)
        self.prevJ = np.zeros((2 * ncon, self.model.nv))
        self.state_i = np.array([-1], dtype=np.int64)

    def reset(self) -> None:
        """Forget the compensator's last rows (as :meth:`RollingCompensator.reset`)."""
        self.state_i[0] = -1

    def advance(
        self, plant: MujocoPlant, control: Callable[[], None] | None, measure: bool
    ) -> None:
        """:meth:`MujocoPlant.advance` on the compiled path (the same steps and checks; the
        warnings and the tilt are read by the slip kernel on measured steps)."""
        m, d = self.model, plant.data
        t0 = d.time
        mujoco.mj_step1(m, d)
        if plant.compensate:
            self.compensate(d)
        if control is not None:
            control()
        mujoco.mj_step2(m, d)
        bad = d.time <= t0
        if not bad and measure:
            meter = plant.slip
            assert isinstance(meter, CompiledSlipMeter)
            count, cos_tilt = meter.measure(d)
            bad = count > plant.unstable
            if not bad and plant.n.has_platform and cos_tilt < COS_TIP:
                check_upright(d, plant.n.chassis)
        elif not bad and control is not None:
            bad = int(self.warn[UNSTABLE_IDX].sum()) > plant.unstable
        if bad:
            err = diverged(d, t0, plant.unstable)
            d.time = t0  # MuJoCo may have reset the data; keep the clock at the failed step
            raise err

    def compensate(self, d: mujoco.MjData) -> None:
        """:class:`.rolling.RollingCompensator` on the contacts of ``d`` (after mj_step1)."""
        ncon = d.ncon
        if ncon > self.cap:
            self._grow(2 * ncon)
        con = d.contact
        self.k.compensate(
            ncon,
            con.geom,
            con.efc_address,
            con.dim,
            self.geom_mask,
            d.efc_J,
            self.model.nv,
            d.qvel,
            d.efc_aref,
            self.inv_h,
            self.state_i,
            self.rows,
            self.key,
            self.prev_key,
            self.prevJ,
        )

    def read(self, d: mujoco.MjData, zeta: np.ndarray | None = None) -> None:
        """q, ζ (the controller's), G and Ġζ along ``zeta`` (default the ζ read) into
        ``self.q``, ``self.z``, ``self.G``, ``self.gdz``."""
        zg = self.z if zeta is None else np.asarray(zeta, dtype=float)
        self.k.admissible(
            d.qpos, d.qvel, d.xmat.reshape(-1), self.ip, self.fp, self.q, self.z, zg, self.G,
            self.gdz, self.R,
        )  # fmt: skip

    def starred(self, d: mujoco.MjData) -> None:
        """The starred terms at the state of ``d`` (after mj_step1) along the ζ of the last
        :meth:`read`, into ``self.Q``, ``self.Bs``, ``self.CD``."""
        mujoco.mj_fullM(self.model, d, self.M)
        self.k.starred(
            self.M, d.qfrc_bias, self.gdz, d.qfrc_passive, self.G, self.act, self.B, self.Q,
            self.Bs, self.CD, self.tmp,
        )  # fmt: skip

    def starred_terms(self, plant: MujocoPlant, zeta: np.ndarray) -> Starred:
        """:meth:`MujocoPlant.starred` on the compiled path (new arrays)."""
        self.read(plant.data, zeta)
        self.starred(plant.data)
        return Starred(Q=self.Q.copy(), B=self.Bs.copy(), CD=self.CD.copy())

    def control(self, plant: MujocoPlant, controller: RobotController) -> np.ndarray:
        """The exact-linearization torque of one control step (the plant's reference
        ``torque`` without a governor): read, the law at the controller's q, the starred
        terms, the solve."""
        d = plant.data
        self.read(d)
        q = plant.sensing.read(float(d.time), self.q, plant.n.has_arm)
        self.starred(d)
        ref, ref_dot = controller.reference(float(d.time), q, self.z)
        assert plant.dynamic is not None
        if not self.k.exact_torque(
            self.Q, self.Bs, self.CD, self.z, ref, ref_dot, plant.dynamic.Km, self.act,
            self.tau, self.rhs,
        ):  # fmt: skip
            raise np.linalg.LinAlgError("the exact-linearization torque is singular or not finite")
        return self.tau.copy()

    def torque_step(self, plant: MujocoPlant, controller: RobotController) -> Callable[[], None]:
        """The control of one step without a governor: :meth:`fused_control`, or the
        compiled arithmetic around the Python law (:meth:`control`)."""
        if self.fused(plant, controller):
            return lambda: self.fused_control(plant, controller)

        def control() -> None:
            tau = self.control(plant, controller)
            plant.data.ctrl[plant.motors.actuators] = plant.sensing.command(tau)

        return control

    def fused(self, plant: MujocoPlant, controller: RobotController) -> bool:
        """Whether a control step can run as one :func:`.kernels.control` call: exact
        sensing, no delay, and both laws compiled (:meth:`RobotController.compiled_laws`)."""
        if self._fused_for is not controller:  # looked up once per controller
            self._fused_for = controller
            laws = controller.compiled_laws()
            self._fused = laws is not None and plant.sensing.exact and plant.sensing.delay == 0
            if laws is not None:
                (kp, self.pp), (ka, self.pa) = laws
                self.law_i = np.array([kp, ka], dtype=np.int64)
        return self._fused

    def fused_control(self, plant: MujocoPlant, controller: RobotController) -> None:
        """One control step's torque into ``ctrl`` (after mj_step1); a law off its chart or
        a singular torque is left to the reference code to report."""
        d = plant.data
        mujoco.mj_fullM(self.model, d, self.M)
        assert plant.dynamic is not None
        r = self.k.control(
            self.qpos, self.qvel, self.xmat, self.M, self.bias, self.passive, self.ip,
            self.fp, self.G, self.gdz, self.R, self.q, self.z, self.act, self.B, self.Q,
            self.Bs, self.CD, self.tmp, self.rhs, self.tau, plant.dynamic.Km, float(d.time),
            self.law_i, self.pp, self.pa, self.zr, self.zrd, self.ctrl, self.motors,
        )  # fmt: skip
        if r == 1:  # the reference raises the chart's error, naming the values
            controller.reference(float(d.time), self.q.copy(), self.z.copy())
        if r != 0:
            raise np.linalg.LinAlgError("the exact-linearization torque is singular or not finite")

    def slip_meter(self, n: ModelIndex, elliptic: bool) -> CompiledSlipMeter:
        """A fresh slip meter of the compiled path."""
        return CompiledSlipMeter(n, elliptic, self.warn)


class FastConfiguration(Configuration):
    """:class:`.configuration.Configuration` whose reads of q and ζ are one kernel call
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


def pack(n: ModelIndex, plant: MujocoPlant) -> tuple[np.ndarray, np.ndarray]:
    """The model's indices and lengths for :func:`.kernels.admissible` (its I_* / F_*)."""
    from nhmm.plants.mujoco import kernels as k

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
