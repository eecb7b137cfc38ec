# mypy: disable-error-code="call-arg, var-annotated"
r"""Whole control steps in compiled code: numba kernels that call MuJoCo's C API.

:func:`control_steps` advances robots by one control step each: for every robot,
``mj_step1``, the J̇q̇ compensation, ``mj_fullM`` and the control
(:func:`.compiled.kernels.control`: q, ζ, G, the compiled law, the starred terms, τ into
``ctrl``), ``mj_step2``, the checks and the slip metrics, then the held physics steps,
with no Python in between. It calls the same kernels as the per-step compiled path
(:mod:`.compiled.kernels`, :mod:`.compiled.contact_kernels`) on views of the robot's
``mjData`` made from its raw address and the layout of :mod:`.capi`, and on each robot's
workspace (the arrays of its :class:`.compiled.step_kernels.StepKernels`), passed as a
table of addresses: one row per robot, so a batch of robots with their own models, laws
and states is one call (and, ``nogil``, one call per thread).

Addresses are uint64 throughout (numba turns uint64 mixed with int64 into a float), so
the layout ``o``, the table and every offset added to an address are uint64.

A robot's step ends early with a status: :data:`DIVERGED` (MuJoCo reset or flagged its
state), :data:`TIPPED` (the chassis beyond 30°), :data:`CHART` (its law's state off the
arm's chart), :data:`SINGULAR` (τ singular or not finite), :data:`CONTACTS` (more
contacts than the workspace holds); the Python side raises the matching error.
"""

from __future__ import annotations

import numba
import numpy as np

from nhmm.plants.mujoco.compiled.contact_kernels import S_LEN as ACC_LEN
from nhmm.plants.mujoco.compiled.contact_kernels import compensate, measure_slip
from nhmm.plants.mujoco.compiled.kernels import F_LEN, I_LEN, control
from nhmm.plants.mujoco.divergence import COS_TIP
from nhmm.plants.mujoco.native import layout as L
from nhmm.plants.mujoco.native.memory import (
    _call2,
    _call3,
    _contacts,
    _count,
    _f64,
    _f64p,
    _field,
    _i32p,
    _i64p,
    _u8p,
)

OK, DIVERGED, TIPPED, CHART, SINGULAR, CONTACTS, LOG_CHART, LOG_STATE = range(8)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _compensate(d, o, t, nd, n, s, geom, adr, dim, frame, friction):  # pragma: no cover
    ncon = _count(d, o[L.O_NCON])
    cap, nv, ngeom = nd[L.D_CAP], nd[L.D_NV], nd[L.D_NGEOM]
    if ncon > cap:
        return False
    _contacts(d, o, ncon, geom, adr, dim, frame, friction)
    nefc = _count(d, o[L.O_NEFC])
    compensate(
        ncon,
        geom,
        adr,
        dim,
        numba.carray(_u8p(t[L.T_MASK]), ngeom),
        _field(d, o[L.O_EFC_J], nefc * nv),
        nv,
        _field(d, o[L.O_QVEL], nv),
        _field(d, o[L.O_EFC_AREF], nefc),
        s[L.S_INV_H],
        numba.carray(_i64p(t[L.T_STATE]), 1),
        numba.carray(_i32p(t[L.T_ROWS]), 2 * cap),
        numba.carray(_i32p(t[L.T_KEY]), 2 * cap),
        numba.carray(_i32p(t[L.T_PKEY]), 2 * cap),
        numba.carray(_f64p(t[L.T_PREVJ]), (2 * cap, nv)),
    )
    return True


@_jit
def robot_step(o, t, n, s, nd, k, t0s, b):  # pragma: no cover - compiled
    """One control step of k physics steps of robot b (module doc); returns its status."""
    m, d = t[L.T_M], t[L.T_D]
    nq, nv, nu, nbody, ngeom, ka, cap = (
        nd[L.D_NQ],
        nd[L.D_NV],
        nd[L.D_NU],
        nd[L.D_NBODY],
        nd[L.D_NGEOM],
        nd[L.D_KA],
        nd[L.D_CAP],
    )
    geom = np.empty((cap, 2), dtype=np.int32)
    adr = np.empty(cap, dtype=np.int32)
    dim = np.empty(cap, dtype=np.int32)
    frame = np.empty((cap, 9))
    friction = np.empty((cap, 1))
    comp = n[L.N_COMPENSATE] != 0
    time = _f64(d + o[L.O_TIME], 1)
    for i in range(k):
        t0 = time[0]
        t0s[b] = t0
        _call2(o[L.F_STEP1], m, d)
        if comp and not _compensate(d, o, t, nd, n, s, geom, adr, dim, frame, friction):
            return CONTACTS
        if i == 0:
            M = _f64(t[L.T_MM], nv * nv).reshape((nv, nv))
            _call3(o[L.F_FULLM], m, d, t[L.T_MM])
            r = control(
                _field(d, o[L.O_QPOS], nq),
                _field(d, o[L.O_QVEL], nv),
                _field(d, o[L.O_XMAT], nbody * 9),
                M,
                _field(d, o[L.O_QFRC_BIAS], nv),
                _field(d, o[L.O_QFRC_PASSIVE], nv),
                numba.carray(_i64p(t[L.T_IP]), I_LEN),
                _f64(t[L.T_FP], F_LEN),
                _f64(t[L.T_G], nv * 4).reshape((nv, 4)),
                _f64(t[L.T_GDZ], nv),
                _f64(t[L.T_R], 18).reshape((2, 3, 3)),
                _f64(t[L.T_Q], 8),
                _f64(t[L.T_Z], 4),
                numba.carray(_i64p(t[L.T_ACT]), ka),
                _f64(t[L.T_B], nv * ka).reshape((nv, ka)),
                _f64(t[L.T_QS], ka * ka).reshape((ka, ka)),
                _f64(t[L.T_BS], ka * ka).reshape((ka, ka)),
                _f64(t[L.T_CD], ka),
                _f64(t[L.T_TMP], ka * nv).reshape((ka, nv)),
                _f64(t[L.T_RHS], ka),
                _f64(t[L.T_TAU], ka),
                s[L.S_KM],
                time[0],
                numba.carray(_i64p(t[L.T_LAW]), 2),
                _f64(t[L.T_PP], n[L.N_PP]),
                _f64(t[L.T_PA], n[L.N_PA]),
                _f64(t[L.T_ZR], 4),
                _f64(t[L.T_ZRD], 4),
                _field(d, o[L.O_CTRL], nu),
                numba.carray(_i64p(t[L.T_MOTORS]), ka),
            )
            if r == 1:
                return CHART
            if r == 2:
                return SINGULAR
        _call2(o[L.F_STEP2], m, d)
        if not time[0] > t0:
            return DIVERGED
        if i == 0:
            ncon = _count(d, o[L.O_NCON])
            if ncon > cap:
                return CONTACTS
            _contacts(d, o, ncon, geom, adr, dim, frame, friction)
            nefc = _count(d, o[L.O_NEFC])
            warn = numba.carray(_i32p(d + o[L.O_WARNING]), nd[L.D_NWARN] * int(o[L.OW_SIZE]) // 4)
            count, cos_tilt = measure_slip(
                ncon,
                geom,
                adr,
                dim,
                friction,
                frame,
                numba.carray(_i64p(t[L.T_PART]), ngeom),
                _field(d, o[L.O_EFC_VEL], nefc),
                _field(d, o[L.O_EFC_FORCE], nefc),
                _field(d, o[L.O_EFC_POS], nefc),
                _count(d, o[L.O_NE]),
                _field(d, o[L.O_XMAT], nbody * 9),
                n[L.N_CHASSIS],
                n[L.N_ELLIPTIC] != 0,
                _f64(t[L.T_ACC], ACC_LEN),
                warn,
                numba.carray(_i64p(t[L.T_UNSTABLE]), n[L.N_NUNSTABLE]),
            )
            if count > n[L.N_UNSTABLE0]:
                return DIVERGED
            if n[L.N_PLATFORM] and cos_tilt < COS_TIP:
                return TIPPED
    return OK


@_jit
def control_steps(ids, o, table, ints, nums, nd, k, status, t0s):  # pragma: no cover
    """One control step of k physics steps for each robot in ``ids`` (rows of the tables);
    its status into ``status[b]``, the start of its last physics step into ``t0s[b]``."""
    for b in ids:
        status[b] = robot_step(o, table[b], ints[b], nums[b], nd, k, t0s, b)
