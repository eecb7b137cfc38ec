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
table of records (:data:`.layout.ROBOT`, read by name): one per robot, so a batch of
robots with their own models, laws and states is one call (and, ``nogil``, one call per
thread).

Addresses are uint64 throughout (numba turns uint64 mixed with int64 into a float), so
the layout ``o``, the table's addresses and every offset added to an address are uint64.

A robot's step ends early with a status: :data:`DIVERGED` (MuJoCo reset or flagged its
state), :data:`TIPPED` (the chassis beyond 30°), :data:`CHART` (its law's state off the
arm's chart), :data:`SINGULAR` (τ singular or not finite), :data:`CONTACTS` (more
contacts than the workspace holds); the Python side raises the matching error. A
step whose law says a plan is due in Python (:data:`nhmm.control.law_kernels.PLAN`)
ends before it starts with :data:`REPLAN`: the Python side makes the plan and runs on
(:meth:`.group.NativeGroup.advance`). A governed robot (``r.governed``) runs its
control step natively while its governor cruises (:mod:`.cruise`), and chooses λ̇ in
compiled code at the steps it does not (:mod:`.govern`). A step that needs Python (a
plan due, a law off its chart, or every such step with ``NativeGroup.rate_choice``
off) stops after ``mj_step1`` and the J̇q̇ compensation with :data:`GOVERN`: the Python
governor sets ``ctrl``, and the next call resumes the step at ``mj_step2``.
"""

from __future__ import annotations

import numba
import numpy as np

from nhmm.control.kernels import robot_at_step
from nhmm.control.law_kernels import PLAN
from nhmm.plants.mujoco.compiled.arguments import (
    SLIP,
    SLIP_LEN,
    Compensator,
    Constraints,
    ContactArrays,
    SlipSetup,
)
from nhmm.plants.mujoco.compiled.contact_kernels import compensate, measure_slip
from nhmm.plants.mujoco.compiled.kernels import control, read_qz
from nhmm.plants.mujoco.divergence import COS_TIP
from nhmm.plants.mujoco.native.cruise import (
    GOV_LEN,
    NATIVE,
    RESUME,
    cruise_before,
    cruise_clear,
    cruise_room,
    part_times,
    start_step,
)
from nhmm.plants.mujoco.native.govern import govern
from nhmm.plants.mujoco.native.memory import (
    _call2,
    _call3,
    _contacts,
    _count,
    _f64,
    _field,
    _i32p,
    _i64p,
    _u8p,
    _vp,
    laws,
    mj_views,
    motors,
    params,
    workspace,
)

OK, DIVERGED, TIPPED, CHART, SINGULAR, CONTACTS, LOG_CHART, LOG_STATE, REPLAN, GOVERN = range(10)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _compensate(d, o, r, nd, geom, adr, dim, frame, friction):  # pragma: no cover
    """The J̇q̇ compensation of robot record ``r`` (after mj_step1); False: too many contacts."""
    ncon = _count(d, o.ncon)
    cap, nv = nd.cap, nd.nv
    if ncon > cap:
        return False
    _contacts(d, o, ncon, geom, adr, dim, frame, friction)
    nefc = _count(d, o.nefc)
    comp = Compensator(
        numba.carray(_u8p(r.mask), nd.ngeom),
        numba.carray(_i64p(r.state), 1),
        numba.carray(_i32p(r.rows), 2 * cap),
        numba.carray(_i32p(r.key), 2 * cap),
        numba.carray(_i32p(r.prev_key), 2 * cap),
        _f64(r.prevJ, 2 * cap * nv).reshape((2 * cap, nv)),
    )
    compensate(
        ContactArrays(ncon, geom, adr, dim, friction, frame),
        _field(d, o.efc_J, nefc * nv),
        _field(d, o.qvel, nv),
        _field(d, o.efc_aref, nefc),
        r.inv_h,
        comp,
    )
    return True


@_jit
def _choose(o, r, nd, m, d, law, g, t, work):  # pragma: no cover - compiled
    """A governed step the cruise did not take: λ̇ chosen in compiled code (:mod:`.govern`,
    :data:`OK`), or :data:`GOVERN` (the Python governor's: the rate choice off, or a step
    that needs Python, ``ctrl`` left to it as the per-step path's
    :func:`.governor.cruising.cruise_or_govern` leaves it).
    """
    return OK if g[NATIVE] != 0.0 and govern(o, r, nd, m, d, law, g, t, work) else GOVERN


@_jit
def _control(o, r, nd, m, d, law, g, t, q, work):  # pragma: no cover - compiled
    """The control of robot record ``r``'s step at t (after mj_step1, q (8,) read before
    it): τ into ``ctrl``. A governed robot's cruises where it can (:mod:`.cruise`), else
    chooses λ̇ (:func:`_choose`).
    """
    acc = _f64(r.acc, SLIP_LEN)
    if r.governed and not (
        cruise_before(g, acc, r.has_platform, t)
        and cruise_clear(g, law.kinds, law.platform, law.arm, t, q)
    ):
        return _choose(o, r, nd, m, d, law, g, t, work)
    _call3(o.mj_fullM, m, d, r.M)
    ws = workspace(r, nd)
    gov = g if r.governed else g[:0]
    status = control(mj_views(d, o, nd), params(r), ws, motors(r, nd), law, r.km, t, gov)
    if r.governed:
        if status != 0 or not cruise_room(g, ws.tau):  # the search, or the reference's error
            return _choose(o, r, nd, m, d, law, g, t, work)
        start_step(g, t, 0.0)
        return OK
    if status == 1:
        return CHART
    if status == 2:
        return SINGULAR
    return OK


@_jit
def scratch(nd):  # pragma: no cover - compiled
    """The arrays a control step fills (contacts' geoms, efc addresses, dimensions, frames,
    μ; q, ζ), made once per call of the loop rather than once per step.
    """
    cap = nd.cap
    return (
        np.empty((cap, 2), dtype=np.int32),
        np.empty(cap, dtype=np.int32),
        np.empty(cap, dtype=np.int32),
        np.empty((cap, 9)),
        np.empty((cap, 1)),
        np.empty(8),
        np.empty(4),
    )


@_jit
def robot_step(o, r, nd, k, t0s, b, work):  # pragma: no cover - compiled
    """One control step of k physics steps of robot b, record ``r`` of the table
    (:data:`.layout.ROBOT`), with MuJoCo's layout ``o`` (:data:`.layout.LAYOUT`), the
    model's sizes ``nd`` (:data:`.layout.SIZES`) and the scratch ``work`` of
    :func:`scratch`; returns its status (this module's doc).
    """
    m, d, cap = r.m, r.d, nd.cap
    geom, adr, dim, frame, friction, q, z = work
    time = _f64(d + o.time, 1)
    law = laws(r)
    g = _f64(r.gov, GOV_LEN + 2 * nd.ka)
    resume = r.governed and g[RESUME] != 0.0  # the Python governor set this step's ctrl
    replans = r.replans  # a law that re-plans from measurements: its check each step
    if (replans or r.governed) and not resume:  # the q the laws' re-planning and σ read
        par = params(r)
        read_qz(_field(d, o.qpos, nd.nq), _field(d, o.qvel, nd.nv), par, par[0].gear_wheels, q, z)
    if replans and not resume:
        if r.governed:  # each at its clock; a change or a plan: the Python governor's step
            tp, ta = part_times(g, time[0])
            robot_at_step(law.kinds[0], law.platform, law.kinds[1], law.arm, tp, ta, q)
        elif (
            robot_at_step(law.kinds[0], law.platform, law.kinds[1], law.arm, time[0], time[0], q)
            == PLAN
        ):
            return REPLAN
    for i in range(k):
        if i == 0 and resume:
            g[RESUME] = 0.0
            t0 = t0s[b]
        else:
            t0 = time[0]
            t0s[b] = t0
            _call2(o.mj_step1, m, d)
            if r.compensate and not _compensate(d, o, r, nd, geom, adr, dim, frame, friction):
                return CONTACTS
        if i == 0 and not resume:
            status = _control(o, r, nd, m, d, law, g, time[0], q, work)
            if status != OK:
                return status
        _call2(o.mj_step2, m, d)
        if not time[0] > t0:
            return DIVERGED
        if i == 0:
            ncon = _count(d, o.ncon)
            if ncon > cap:
                return CONTACTS
            _contacts(d, o, ncon, geom, adr, dim, frame, friction)
            nefc = _count(d, o.nefc)
            warn = numba.carray(_i32p(d + o.warning), nd.nwarn * int(o.w_size) // 4)
            efc = Constraints(
                _field(d, o.efc_vel, nefc),
                _field(d, o.efc_force, nefc),
                _field(d, o.efc_pos, nefc),
                _count(d, o.ne),
            )
            setup = SlipSetup(
                numba.carray(_i64p(r.part), nd.ngeom),
                r.chassis,
                r.elliptic,
                numba.carray(_i64p(r.unstable), r.n_unstable),
            )
            count, cos_tilt = measure_slip(
                ContactArrays(ncon, geom, adr, dim, friction, frame),
                efc,
                _field(d, o.xmat, nd.nbody * 9),
                warn,
                setup,
                numba.carray(_vp(r.acc), 1, SLIP),
            )
            if count > r.unstable0:
                return DIVERGED
            if r.has_platform and cos_tilt < COS_TIP:
                return TIPPED
    return OK


@_jit
def control_steps(ids, layout, robots, sizes, k, status, t0s):  # pragma: no cover
    """One control step of k physics steps for each robot in ``ids`` (records of
    ``robots``, :data:`.layout.ROBOT`; ``layout`` and ``sizes`` one record each); its
    status into ``status[b]``, the start of its last physics step into ``t0s[b]``.
    """
    o, nd = layout[0], sizes[0]
    work = scratch(nd)
    for b in ids:
        status[b] = robot_step(o, robots[b], nd, k, t0s, b, work)
