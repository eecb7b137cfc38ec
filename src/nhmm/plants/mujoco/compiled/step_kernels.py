"""The mujoco plant's compiled path: numba kernels (:mod:`.kernels`) over MuJoCo's arrays.

:func:`kernels` loads them once (:mod:`nhmm.compiled`: where numba cannot load, a warning
and the reference path). The reference is the NumPy code of :mod:`.mujoco.rolling`,
:mod:`.mujoco.slip`, :mod:`.mujoco.configuration`, :mod:`.mujoco.admissible` and
:mod:`nhmm.control.dynamic`, which the compiled path is tested against
(``tests/test_compiled.py``).

:class:`StepKernels` binds the kernels to one plant: its packed indices, its scratch
arrays, the compensator's memory of the last step's rows, its slip meter's accumulators
(:mod:`.slip`), and, where it loads, its native path (:mod:`.native.steps`).
"""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType

import mujoco
import numpy as np

from nhmm.compiled import load
from nhmm.control.base import RobotController
from nhmm.control.dynamic import Starred
from nhmm.control.governor import GovernedController
from nhmm.plants.mujoco.compiled.arguments import SLIP, Laws, MjViews, Motors, Workspace, pack
from nhmm.plants.mujoco.compiled.slip import CompiledSlipMeter
from nhmm.plants.mujoco.divergence import (
    COS_TIP,
    check_upright,
    stop_diverged,
    unstable_count,
)
from nhmm.plants.mujoco.governor import cruising
from nhmm.plants.mujoco.index import ModelIndex
from nhmm.plants.mujoco.native.cruise import GOV_LEN, NO_GOV
from nhmm.plants.mujoco.native.steps import NativeSteps
from nhmm.plants.mujoco.reference.step import reference_torque
from nhmm.plants.mujoco.rolling import rolling_geoms
from nhmm.plants.mujoco.stepper import StepPlant

KERNELS = "nhmm.plants.mujoco.compiled.kernels"
CONTACT_CAP = 128
"""Contacts the compiled path's buffers hold (the robot makes about 10; more stops a run
with a message, see :mod:`.native.kernels`)."""


def kernels(choice: bool | None = None) -> ModuleType | None:
    """The plant's kernel module, or None for the reference path (:func:`nhmm.compiled.load`)."""
    return load(KERNELS, choice)


class StepKernels:
    """The compiled path of one mujoco plant, a :class:`.stepper.Stepper`: its kernels,
    the model's parameters and the robot's arrays they work on (this module's doc).

    Args:
        plant: The plant (its model, data, indices, motors and feedback choice).
        k: The kernel module (:func:`kernels`).
    """

    def __init__(self, plant: StepPlant, k: ModuleType) -> None:
        self.k = k
        m, n = plant.model, plant.index
        self.model = m
        self.inv_h = 1.0 / m.opt.timestep
        self.geom_mask = rolling_geoms(m, n.rolling_bodies)
        r = plant.ratios
        self.par = pack(n, r.a2, r.a3, plant.arm_feedback == "gear_wheels")
        """The model's parameters (:data:`.arguments.PARAMS`, shape (1,))."""
        act = np.array(plant.active, dtype=np.int64)
        B = np.ascontiguousarray(plant.B)
        self.motors = Motors(act, B, np.array(plant.motors.actuators, dtype=np.int64))
        """The motors' velocities, moments and actuators (:class:`.arguments.Motors`)."""
        nv, ka = m.nv, len(act)
        self.ws = Workspace(
            q=np.zeros(8), z=np.zeros(4), G=np.zeros((nv, 4)), gdz=np.zeros(nv),
            R=np.zeros((2, 3, 3)), M=np.zeros((nv, nv)), Q=np.zeros((ka, ka)),
            Bs=np.zeros((ka, B.shape[1])), CD=np.zeros(ka), tmp=np.zeros((ka, nv)),
            rhs=np.zeros(ka), tau=np.zeros(ka), zr=np.zeros(4), zrd=np.zeros(4),
        )  # fmt: skip
        """The robot's scratch arrays and results (:class:`.arguments.Workspace`)."""
        d = plant.data
        self.warn = d.warning.number  # a view: MuJoCo's counts as they grow
        # views of the data's fixed arrays (not the per-step arena), taken once
        self.mj = MjViews(
            qpos=d.qpos, qvel=d.qvel, xmat=d.xmat.reshape(-1), bias=d.qfrc_bias,
            passive=d.qfrc_passive, ctrl=d.ctrl,
        )  # fmt: skip
        """Views of the data's arrays the kernels read and write (:class:`.arguments.MjViews`)."""
        self.laws: Laws | None = None
        """The controller's compiled laws (:meth:`fused`), None until looked up or if none."""
        # plain tuples cross numba's dispatcher faster than named ones (.arguments)
        self._mj, self._ws, self._motors = tuple(self.mj), tuple(self.ws), tuple(self.motors)
        self._laws: tuple[np.ndarray, ...] = ()
        self.acc = np.zeros(1, dtype=SLIP)
        self.part = n.part.astype(np.int64)
        self._fused_for: RobotController | None = None
        self._fused = False
        self._grow(CONTACT_CAP)
        self.native: NativeSteps | None = None
        """Whole control steps in compiled code (:mod:`.native.steps`), when it loads."""
        self.governed = self.replans = False
        """Governed, cruising in compiled code (:mod:`.governor.cruising`); a law re-plans."""
        self.gov_state = np.zeros(GOV_LEN + 2 * ka)
        """The governor's clock and cruise limits (:mod:`.native.cruise`)."""
        self.reset()

    def _grow(self, ncon: int) -> None:
        self.cap = ncon
        self._fused_for = None  # the native path's table holds the old buffers' addresses
        self.rows = np.zeros(2 * ncon, dtype=np.int32)
        self.key = np.zeros(2 * ncon, dtype=np.int32)
        self.prev_key = np.zeros(2 * ncon, dtype=np.int32)
        self.prevJ = np.zeros((2 * ncon, self.model.nv))
        self.state_i = np.array([-1], dtype=np.int64)
        # the compensator's memory, a plain tuple for numba's dispatcher (.arguments)
        self._comp = (self.geom_mask, self.state_i, self.rows, self.key, self.prev_key, self.prevJ)

    def reset(self) -> None:
        """Forget the compensator's last rows (as :meth:`RollingCompensator.reset`)."""
        self.state_i[0] = -1

    def advance(self, plant: StepPlant, control: Callable[[], None] | None, measure: bool) -> None:
        """:meth:`.plant.MujocoPlant.advance` on the compiled path (the same steps and checks; the
        warnings and the tilt are read by the slip kernel on measured steps).
        """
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
            if not bad and plant.index.has_platform and cos_tilt < COS_TIP:
                check_upright(d, plant.index.chassis)
        elif not bad and control is not None:
            bad = unstable_count(d) > plant.unstable
        if bad:
            stop_diverged(d, t0, plant.unstable)

    def fused_step(self, plant: StepPlant, controller: RobotController, k: int) -> None:
        """A whole control step of ``k`` physics steps with a compiled law: one call of the
        native path (:mod:`.native.steps`), or, where it cannot load (no C compiler),
        :meth:`fused_control` between the per-step kernels: kept because the Python law
        in its place costs 1.15x to 1.21x per control step (7.1 NCS, medians of 30
        interleaved pairs of 100 steps, two runs of ``benchmarks/fourth_variant.py`` on
        2026-12-17), and because ``tests/test_compiled.py`` holds the native path to it
        bit for bit (the C-API layer apart from the kernels).
        """
        native = self.native
        if native is not None:
            native.restart(0, plant.unstable)
            native.step(native.ONE, k)
            if native.status[0]:
                native.fail(0, plant, controller)
            return
        self.advance(plant, lambda: self.fused_control(plant, controller), True)
        for _ in range(k - 1):
            self.advance(plant, None, False)

    def compensate(self, d: mujoco.MjData) -> None:
        """:class:`.mujoco.rolling.RollingCompensator` on the contacts of ``d`` (after mj_step1)."""
        ncon = d.ncon
        if ncon > self.cap:
            self._grow(2 * ncon)
        con = d.contact
        self.k.compensate(
            (ncon, con.geom, con.efc_address, con.dim, con.friction, con.frame),
            d.efc_J,
            d.qvel,
            d.efc_aref,
            self.inv_h,
            self._comp,
        )

    def read(self, d: mujoco.MjData, zeta: np.ndarray | None = None) -> None:
        """q, ζ (the controller's), G and Ġζ along ``zeta`` (default the ζ read) into
        ``ws.q``, ``ws.z``, ``ws.G``, ``ws.gdz`` (:func:`.kernels.admissible`).
        """
        mj, ws = self.mj, self.ws
        zg = ws.z if zeta is None else np.asarray(zeta, dtype=float)
        self.k.admissible(mj.qpos, mj.qvel, mj.xmat, self.par, ws.q, ws.z, zg, ws.G, ws.gdz, ws.R)

    def starred(self, d: mujoco.MjData) -> None:
        """The starred terms at the state of ``d`` (after mj_step1) along the ζ of the last
        :meth:`read`, into ``ws.Q``, ``ws.Bs``, ``ws.CD``.
        """
        ws, mj, mo = self.ws, self.mj, self.motors
        mujoco.mj_fullM(self.model, d, ws.M)
        self.k.starred(
            ws.M, mj.bias, ws.gdz, mj.passive, ws.G, mo.act, mo.B, ws.Q, ws.Bs, ws.CD, ws.tmp
        )

    def starred_terms(self, plant: StepPlant, zeta: np.ndarray) -> Starred:
        """:meth:`.plant.MujocoPlant.starred` on the compiled path (new arrays)."""
        self.read(plant.data, zeta)
        self.starred(plant.data)
        ws = self.ws
        return Starred(Q=ws.Q.copy(), B=ws.Bs.copy(), CD=ws.CD.copy())

    def control(self, plant: StepPlant, controller: RobotController) -> np.ndarray:
        """The exact-linearization torque of one control step (the plant's reference
        ``torque`` without a governor): read, the law at the controller's q, the starred
        terms, the solve.
        """
        d, ws = plant.data, self.ws
        self.read(d)
        q = plant.sensing.read(float(d.time), ws.q, plant.index.has_arm)
        self.starred(d)
        ref, ref_dot = controller.reference(float(d.time), q, ws.z)
        assert plant.dynamic is not None
        if not self.k.exact_torque(
            ws.Q, ws.Bs, ws.CD, ws.z, ref, ref_dot, plant.dynamic.Km, self.motors.act, ws.tau,
            ws.rhs,
        ):  # fmt: skip
            raise np.linalg.LinAlgError("the exact-linearization torque is singular or not finite")
        return ws.tau.copy()

    def torque_step(
        self,
        plant: StepPlant,
        controller: RobotController,
        gov: GovernedController | None,
        dt: float,
    ) -> Callable[[], None]:
        """The control of one step that is not :meth:`fused`: a governed one as the
        reference (on the compiled starred terms), else the compiled arithmetic around the
        Python law (:meth:`control`).
        """
        if gov is not None:
            if self.fused(plant, controller) and self.governed:
                return lambda: cruising.cruise_or_govern(self, plant, gov, dt)
            return lambda: reference_torque(plant, controller, gov, dt)

        def control() -> None:
            tau = self.control(plant, controller)
            plant.data.ctrl[plant.motors.actuators] = plant.sensing.command(tau)

        return control

    def fused(self, plant: StepPlant, controller: RobotController) -> bool:
        """Whether a control step can run as one :func:`.kernels.control` call: exact
        sensing, no delay, and both laws compiled (:meth:`RobotController.compiled_laws`,
        or a governor that cruises in compiled code, :mod:`.governor.cruising`).
        """
        if self._fused_for is not controller:  # looked up once per controller
            self._fused_for = controller
            laws = controller.compiled_laws()
            self.governed = False
            self.replans = controller.replans
            if laws is None and isinstance(controller, GovernedController):
                laws = cruising.cruise_laws(plant, controller, self.gov_state)
                self.governed = laws is not None
            self._fused = laws is not None and plant.sensing.exact and plant.sensing.delay == 0
            if laws is not None:
                (kp, pp), (ka, pa) = laws
                self.laws = Laws(np.array([kp, ka], dtype=np.int64), pp, pa)
                self._laws = tuple(self.laws)
            self.native = NativeSteps.of([plant]) if self._fused else None
        return self._fused

    def why_not_native(self, plant: StepPlant, controller: RobotController) -> str | None:
        """:meth:`.plant.MujocoPlant.why_not_native` of a plant on the compiled path."""
        if isinstance(controller, GovernedController) and controller.limits is not None:
            why = cruising.why_not_cruising(controller)
            if why is not None:
                return f"it is governed and its governor cannot cruise natively: {why}"
        if plant.dynamic is None:
            return "its motors run the PI servo, not the exact linearization"
        if not self.fused(plant, controller) or self.native is None:
            return "a law is not compiled or re-plans, or the encoders are noisy or delayed"
        return None

    def fused_control(self, plant: StepPlant, controller: RobotController) -> None:
        """One control step's torque into ``ctrl`` (after mj_step1); a law off its chart or
        a singular torque is left to the reference code to report.
        """
        d = plant.data
        mujoco.mj_fullM(self.model, d, self.ws.M)
        assert plant.dynamic is not None
        t = float(d.time)
        r = self.k.control(
            self._mj, self.par, self._ws, self._motors, self._laws, plant.dynamic.Km, t, NO_GOV
        )
        if r == 1:  # the reference raises the chart's error, naming the values
            controller.reference(t, self.ws.q.copy(), self.ws.z.copy())
        if r != 0:
            raise np.linalg.LinAlgError("the exact-linearization torque is singular or not finite")

    def slip_meter(self, n: ModelIndex, elliptic: bool) -> CompiledSlipMeter:
        """A fresh slip meter of the compiled path."""
        return CompiledSlipMeter(n, elliptic, self.warn, self.acc)
