# mypy: disable-error-code="call-arg, var-annotated"
r"""Whole control steps in compiled code: numba kernels that call MuJoCo's C API.

:func:`control_steps` advances robots by one control step each: for every robot,
``mj_step1``, the J̇q̇ compensation, ``mj_fullM`` and the control (:func:`.kernels.control`:
q, ζ, G, the compiled law, the starred terms, τ into ``ctrl``), ``mj_step2``, the checks
and the slip metrics, then the held physics steps, with no Python in between. It calls
the same kernels as the per-step compiled path (:mod:`.kernels`, :mod:`.contact_kernels`)
on views of the robot's ``mjData`` made from its raw address and the layout of
:mod:`.capi`, and on each robot's workspace (the arrays of its
:class:`.compiled.StepKernels`), passed as a table of addresses: one row per robot, so a
batch of robots with their own models, laws and states is one call (and, ``nogil``, one
call per thread).

Addresses are uint64 throughout (numba turns uint64 mixed with int64 into a float), so
the layout ``o``, the table and every offset added to an address are uint64.

A robot's step ends early with a status: :data:`DIVERGED` (MuJoCo reset or flagged its
state), :data:`TIPPED` (the chassis beyond 30°), :data:`CHART` (its law's state off the
arm's chart), :data:`SINGULAR` (τ singular or not finite), :data:`CONTACTS` (more
contacts than the workspace holds); the Python side raises the matching error.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from nhmm.plants.mujoco.contact_kernels import S_LEN as ACC_LEN
from nhmm.plants.mujoco.contact_kernels import compensate, measure_slip
from nhmm.plants.mujoco.divergence import TIP_OVER_RAD
from nhmm.plants.mujoco.kernels import F_LEN, I_LEN, control

# ----- the layout array (capi.offsets_array) ---------------------------------------------------
(O_TIME, O_QPOS, O_QVEL, O_CTRL, O_XMAT, O_QFRC_BIAS, O_QFRC_PASSIVE, O_ACTUATOR_FORCE) = range(8)
(O_EFC_J, O_EFC_AREF, O_EFC_VEL, O_EFC_FORCE, O_EFC_POS, O_CONTACT) = range(8, 14)
(O_NCON, O_NEFC, O_NE, O_WARNING) = range(14, 18)
(OC_GEOM, OC_EFC_ADDRESS, OC_DIM, OC_FRAME, OC_FRICTION, OC_SIZE) = range(18, 24)
(OW_SIZE, OW_NUMBER, F_STEP1, F_STEP2, F_FULLM) = range(24, 29)
O_LEN = 29
# ----- a robot's row of addresses (T) --------------------------------------------------------
(T_M, T_D, T_IP, T_FP, T_G, T_GDZ, T_R, T_MM, T_Q, T_Z, T_QS, T_BS, T_CD, T_TMP) = range(14)
(T_RHS, T_TAU, T_ZR, T_ZRD, T_B, T_ACT, T_MOTORS, T_LAW, T_PP, T_PA, T_MASK) = range(14, 25)
(T_PART, T_STATE, T_ROWS, T_KEY, T_PKEY, T_PREVJ, T_ACC, T_UNSTABLE) = range(25, 33)
T_LEN = 33
# ----- a robot's integers (N) and numbers (S) ------------------------------------------------
N_COMPENSATE, N_CHASSIS, N_ELLIPTIC, N_UNSTABLE0, N_PP, N_PA, N_PLATFORM, N_NUNSTABLE = range(8)
N_LEN = 8
S_KM, S_INV_H = range(2)
S_LEN = 2
# ----- the model's sizes (shared by a batch) -------------------------------------------------
D_NQ, D_NV, D_NU, D_NBODY, D_NGEOM, D_KA, D_CAP, D_NWARN = range(8)
D_LEN = 8

OK, DIVERGED, TIPPED, CHART, SINGULAR, CONTACTS = range(6)
COS_TIP = math.cos(TIP_OVER_RAD)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


def _pointer_to(item: types.Type, ir_item: ir.Type):
    """An intrinsic that turns an address (uint64) into a pointer to ``item``."""

    @intrinsic
    def pointer(typingctx, addr):
        def codegen(context, builder, sig, args):
            return builder.inttoptr(args[0], ir_item.as_pointer())

        return types.CPointer(item)(types.uint64), codegen

    return pointer


_f64p = _pointer_to(types.float64, ir.DoubleType())
_i32p = _pointer_to(types.int32, ir.IntType(32))
_i64p = _pointer_to(types.int64, ir.IntType(64))
_u8p = _pointer_to(types.uint8, ir.IntType(8))


@intrinsic
def _u64(typingctx, addr):
    """The 8-byte word at an address (a pointer field of mjData)."""

    def codegen(context, builder, sig, args):
        return builder.load(builder.inttoptr(args[0], ir.IntType(64).as_pointer()))

    return types.uint64(types.uint64), codegen


@intrinsic
def _call2(typingctx, fn, a, b):
    """fn(a, b) for a C function void(const mjModel*, mjData*) at address fn."""

    def codegen(context, builder, sig, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], vp), builder.inttoptr(args[2], vp)])
        return context.get_dummy_value()

    return types.void(types.uint64, types.uint64, types.uint64), codegen


@intrinsic
def _call3(typingctx, fn, a, b, c):
    """fn(a, b, c) for a C function void(const mjModel*, const mjData*, mjtNum*)."""

    def codegen(context, builder, sig, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp, vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(a_, vp) for a_ in args[1:]])
        return context.get_dummy_value()

    return types.void(types.uint64, types.uint64, types.uint64, types.uint64), codegen


@_jit
def _f64(addr, n):  # pragma: no cover - compiled
    return numba.carray(_f64p(addr), n)


@_jit
def _field(d, off, n):  # pragma: no cover - compiled
    """The mjtNum array of n entries that mjData field at byte offset ``off`` points to."""
    return numba.carray(_f64p(_u64(d + off)), n)


@_jit
def _count(d, off):  # pragma: no cover - compiled
    return numba.carray(_i32p(d + off), 1)[0]


@_jit
def _contacts(d, o, ncon, geom, adr, dim, frame, friction):  # pragma: no cover - compiled
    """The contacts' geoms, efc addresses, dimensions, frames and μ into arrays."""
    base = _u64(d + o[O_CONTACT])
    size = o[OC_SIZE]
    for i in range(ncon):
        c = base + numba.uint64(i) * size
        g = numba.carray(_i32p(c + o[OC_GEOM]), 2)
        geom[i, 0], geom[i, 1] = g[0], g[1]
        adr[i] = numba.carray(_i32p(c + o[OC_EFC_ADDRESS]), 1)[0]
        dim[i] = numba.carray(_i32p(c + o[OC_DIM]), 1)[0]
        fr = numba.carray(_f64p(c + o[OC_FRAME]), 9)
        for j in range(9):
            frame[i, j] = fr[j]
        friction[i, 0] = numba.carray(_f64p(c + o[OC_FRICTION]), 1)[0]


@_jit
def _compensate(d, o, t, nd, n, s, geom, adr, dim, frame, friction):  # pragma: no cover
    ncon = _count(d, o[O_NCON])
    cap, nv, ngeom = nd[D_CAP], nd[D_NV], nd[D_NGEOM]
    if ncon > cap:
        return False
    _contacts(d, o, ncon, geom, adr, dim, frame, friction)
    nefc = _count(d, o[O_NEFC])
    compensate(
        ncon, geom, adr, dim, numba.carray(_u8p(t[T_MASK]), ngeom),
        _field(d, o[O_EFC_J], nefc * nv), nv, _field(d, o[O_QVEL], nv),
        _field(d, o[O_EFC_AREF], nefc), s[S_INV_H],
        numba.carray(_i64p(t[T_STATE]), 1), numba.carray(_i32p(t[T_ROWS]), 2 * cap),
        numba.carray(_i32p(t[T_KEY]), 2 * cap), numba.carray(_i32p(t[T_PKEY]), 2 * cap),
        numba.carray(_f64p(t[T_PREVJ]), (2 * cap, nv)),
    )  # fmt: skip
    return True


@_jit
def robot_step(o, t, n, s, nd, k, t0s, b):  # pragma: no cover - compiled
    """One control step of k physics steps of robot b (module doc); returns its status."""
    m, d = t[T_M], t[T_D]
    nq, nv, nu, nbody, ngeom, ka, cap = (
        nd[D_NQ], nd[D_NV], nd[D_NU], nd[D_NBODY], nd[D_NGEOM], nd[D_KA], nd[D_CAP]
    )  # fmt: skip
    geom = np.empty((cap, 2), dtype=np.int32)
    adr = np.empty(cap, dtype=np.int32)
    dim = np.empty(cap, dtype=np.int32)
    frame = np.empty((cap, 9))
    friction = np.empty((cap, 1))
    comp = n[N_COMPENSATE] != 0
    time = _f64(d + o[O_TIME], 1)
    for i in range(k):
        t0 = time[0]
        t0s[b] = t0
        _call2(o[F_STEP1], m, d)
        if comp and not _compensate(d, o, t, nd, n, s, geom, adr, dim, frame, friction):
            return CONTACTS
        if i == 0:
            M = _f64(t[T_MM], nv * nv).reshape((nv, nv))
            _call3(o[F_FULLM], m, d, t[T_MM])
            r = control(
                _field(d, o[O_QPOS], nq), _field(d, o[O_QVEL], nv),
                _field(d, o[O_XMAT], nbody * 9), M, _field(d, o[O_QFRC_BIAS], nv),
                _field(d, o[O_QFRC_PASSIVE], nv), numba.carray(_i64p(t[T_IP]), I_LEN),
                _f64(t[T_FP], F_LEN), _f64(t[T_G], nv * 4).reshape((nv, 4)), _f64(t[T_GDZ], nv),
                _f64(t[T_R], 18).reshape((2, 3, 3)), _f64(t[T_Q], 8), _f64(t[T_Z], 4),
                numba.carray(_i64p(t[T_ACT]), ka), _f64(t[T_B], nv * ka).reshape((nv, ka)),
                _f64(t[T_QS], ka * ka).reshape((ka, ka)), _f64(t[T_BS], ka * ka).reshape((ka, ka)),
                _f64(t[T_CD], ka), _f64(t[T_TMP], ka * nv).reshape((ka, nv)), _f64(t[T_RHS], ka),
                _f64(t[T_TAU], ka), s[S_KM], time[0], numba.carray(_i64p(t[T_LAW]), 2),
                _f64(t[T_PP], n[N_PP]), _f64(t[T_PA], n[N_PA]), _f64(t[T_ZR], 4),
                _f64(t[T_ZRD], 4), _field(d, o[O_CTRL], nu), numba.carray(_i64p(t[T_MOTORS]), ka),
            )  # fmt: skip
            if r == 1:
                return CHART
            if r == 2:
                return SINGULAR
        _call2(o[F_STEP2], m, d)
        if not time[0] > t0:
            return DIVERGED
        if i == 0:
            ncon = _count(d, o[O_NCON])
            if ncon > cap:
                return CONTACTS
            _contacts(d, o, ncon, geom, adr, dim, frame, friction)
            nefc = _count(d, o[O_NEFC])
            warn = numba.carray(_i32p(d + o[O_WARNING]), nd[D_NWARN] * int(o[OW_SIZE]) // 4)
            count, cos_tilt = measure_slip(
                ncon, geom, adr, dim, friction, frame, numba.carray(_i64p(t[T_PART]), ngeom),
                _field(d, o[O_EFC_VEL], nefc), _field(d, o[O_EFC_FORCE], nefc),
                _field(d, o[O_EFC_POS], nefc), _count(d, o[O_NE]), _field(d, o[O_XMAT], nbody * 9),
                n[N_CHASSIS], n[N_ELLIPTIC] != 0, _f64(t[T_ACC], ACC_LEN), warn,
                numba.carray(_i64p(t[T_UNSTABLE]), n[N_NUNSTABLE]),
            )  # fmt: skip
            if count > n[N_UNSTABLE0]:
                return DIVERGED
            if n[N_PLATFORM] and cos_tilt < COS_TIP:
                return TIPPED
    return OK


@_jit
def control_steps(ids, o, table, ints, nums, nd, k, status, t0s):  # pragma: no cover
    """One control step of k physics steps for each robot in ``ids`` (rows of the tables);
    its status into ``status[b]``, the start of its last physics step into ``t0s[b]``."""
    for b in ids:
        status[b] = robot_step(o, table[b], ints[b], nums[b], nd, k, t0s, b)


def warm() -> None:
    """Load the kernels from numba's cache (or compile them) before the first step."""
    ids = np.zeros(0, dtype=np.int64)
    z = np.zeros((0, T_LEN), dtype=np.uint64)
    zi = np.zeros((0, N_LEN), dtype=np.int64)
    zf = np.zeros((0, S_LEN))
    control_steps(ids, np.zeros(O_LEN, dtype=np.uint64), z, zi, zf, np.zeros(D_LEN, dtype=np.int64),
                  1, np.zeros(0, dtype=np.int64), np.zeros(0))  # fmt: skip
