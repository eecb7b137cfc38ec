# mypy: disable-error-code="call-arg, var-annotated"
"""The governor's rate choice in compiled code: a governed step that does not cruise.

:func:`govern` is :meth:`.governor.governing.Governing.torque` on the native loop, after
``mj_step1`` and the J̇q̇ compensation: the re-projection after a jump, the torque line
τ₀ + λ̇ τ₁, the cruise, β̂'s adaptation, λ̇'s bounds ahead of a known jump, and the search
(:func:`.governor.search.decide`), each from the functions the Python governor calls
(:mod:`nhmm.control.retiming`, :mod:`.governor.search`, :mod:`.cruise`). Its exact solves
are MuJoCo's ``mj_fwdActuation``, ``mj_fwdAcceleration`` and ``mj_fwdConstraint`` called by
address on the robot's own ``mjData`` (the calls ``mj_step2`` makes next, which recomputes
all they write from the same inputs; the Python governor solves on a copy): the overload of
:func:`nhmm.control.retiming.evaluate` below.

A step whose law asks for a plan, whose laws are off a chart, or whose torque is singular
is handed to the Python governor (:data:`.kernels.GOVERN`), which plans or raises.
A singular or non-finite τ₁ is not checked here: the Python governor does not either
(``np.linalg.solve`` raises on an exactly singular B*, after τ₀'s solve succeeded on it).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

from nhmm.compiled import register_jitables
from nhmm.control.law_kernels import FIRST, PLAN
from nhmm.control.retiming import (
    SEARCH_ITERATIONS,
    adapted_brake,
    brake_binds,
    evaluate,
    rate_limits,
    reprojected,
)
from nhmm.kinematics.chart_kernels import AT_CODE, AT_T
from nhmm.plants.mujoco.compiled.arguments import SLIP_LEN
from nhmm.plants.mujoco.compiled.contact_kernels import GEAR, WHEEL
from nhmm.plants.mujoco.compiled.dynamic_kernels import exact_torque, solve, starred
from nhmm.plants.mujoco.compiled.kernels import admissible
from nhmm.plants.mujoco.governor.search import chord_slope, decide, lag_ahead, line_excess
from nhmm.plants.mujoco.native.cruise import (
    BETA,
    BRAKE,
    CRUISE_M,
    DT,
    FRICTION_M,
    JUMP,
    LAM0,
    LAM_DOT,
    LAM_MIN,
    RATE,
    ROOM,
    S0,
    T0,
    TORQUE_M,
    clock_at,
    clock_sigma,
    cruise_before,
    cruise_room,
    governed_reference,
    part_times,
    start_step,
)
from nhmm.plants.mujoco.native.memory import (
    _call2,
    _call3,
    _contacts,
    _count,
    _f64,
    _field,
    _i64p,
    mj_views,
    motors,
    params,
    workspace,
)

register_jitables()  # the shared arithmetic, before this module's kernels compile

PROBLEM_LEN = 20
"""Entries of a compiled search problem (:func:`_problem`)."""

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _solve(pr, lam_dot):  # pragma: no cover - compiled
    """The contact rows' forces (k, 3) under τ₀ + λ̇ τ₁ into ``pr``'s f: the calls of
    ``mj_step2`` up to the constraint forces, on the robot's ``mjData``.
    """
    m, d, fa, fb, fc, ctrl, efc = pr[1], pr[2], pr[3], pr[4], pr[5], pr[6], pr[7]
    ids, sel, tau0, tau1, f = pr[8], pr[9], pr[10], pr[11], pr[15]
    for i in range(ids.shape[0]):
        ctrl[ids[i]] = tau0[i] + lam_dot * tau1[i]
    _call2(fa, m, d)
    _call2(fb, m, d)
    _call2(fc, m, d)
    for k in range(f.shape[0]):
        for j in range(3):
            f[k, j] = efc[sel[3 * k + j]]


@overload(evaluate)
def _evaluate_native(excess, lam_dot):  # pragma: no cover - typing
    """``evaluate`` of a compiled problem: an exact solve and the chord when its contacts
    are active (``TractionLimits.chord`` then ``excess()``), else the torque line alone.
    """
    if isinstance(excess, types.BaseTuple) and len(excess) == PROBLEM_LEN:

        def impl(excess, lam_dot):
            active = excess[0]
            tau0, tau1, lim_t, f0, slope = (
                excess[10],
                excess[11],
                excess[12],
                excess[13],
                excess[14],
            )
            mu, norm, mf = excess[16], excess[17], excess[18]
            if active:
                _solve(excess, lam_dot)
                chord_slope(excess[15], f0, lam_dot, slope)
            return line_excess(tau0, tau1, lim_t, f0, slope, mu, norm, mf, active, lam_dot)

        return impl
    return None


@_jit
def _rows(r, nd, ncon, geom, adr, dim, friction, sel, mu):  # pragma: no cover - compiled
    """The wheel's, then the gear's contact rows (efc rows of each, 3 per contact) and μ:
    :meth:`.mujoco.slip.SlipMeter.rows`. Returns how many contacts.
    """
    part = numba.carray(_i64p(r.part), nd.ngeom)
    k = 0
    for label in (WHEEL, GEAR):
        for i in range(ncon):
            if dim[i] < 3 or adr[i] < 0:
                continue
            if max(part[geom[i, 0]], part[geom[i, 1]]) != label:
                continue
            for j in range(3):
                sel[3 * k + j] = adr[i] + j
            mu[k] = friction[i, 0]
            k += 1
    return k


@_jit
def govern(o, r, nd, m, d, law, g, t, work):  # pragma: no cover - compiled
    """The control of a governed step the cruise did not take, after ``mj_step1`` and the
    compensation (module doc), with the step's scratch ``work`` (:func:`.kernels.scratch`):
    τ into ``ctrl`` and the clock's step started in ``g``
    (True), or False: the Python governor takes the step (:data:`.kernels.GOVERN`) and
    makes the plan that is due, or raises the reference's error off a chart or at a
    singular τ (a re-projection made here first is in ``g``'s clock, as it would be there).
    """
    kinds, pp, pa = law.kinds, law.platform, law.arm
    times = part_times(g, t)
    for j in range(2):
        p = pp if j == 0 else pa
        if kinds[j] >= FIRST and p[AT_T] == times[j] and p[AT_CODE] == PLAN:
            return False  # a plan is due: Python makes it
    _call3(o.mj_fullM, m, d, r.M)
    mj, ws, par, mot = mj_views(d, o, nd), workspace(r, nd), params(r), motors(r, nd)
    admissible(mj.qpos, mj.qvel, mj.xmat, par, ws.q, ws.z, ws.z, ws.G, ws.gdz, ws.R)
    q, z, act, ka = ws.q, ws.z, mot.act, mot.act.shape[0]
    sigma_q = clock_sigma(g, kinds, pp, pa, t, q)
    cmd, cmd_dot, mz, zf = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    if math.isnan(sigma_q) or governed_reference(
        g, kinds, pp, pa, t, q, z, False, cmd, cmd_dot, mz, zf
    ):
        return False  # off a chart: Python raises the reference's error
    starred(ws.M, mj.bias, ws.gdz, mj.passive, ws.G, act, mot.B, ws.Q, ws.Bs, ws.CD, ws.tmp)
    if g[JUMP] != 0.0:  # the law jumped during the last step: meet the robot there
        zr_a, mv_a = np.empty(ka), np.empty(ka)
        for a in range(ka):
            zr_a[a], mv_a[a] = mz[act[a]], z[act[a]] - zf[act[a]]
        lam_p = reprojected(ws.Q, zr_a, mv_a, g[LAM_MIN])
        g[JUMP] = 0.0
        s, lam = clock_at(g, t)
        if lam_p < lam:
            g[T0], g[S0], g[LAM0], g[LAM_DOT] = t, s, lam_p, 0.0
            governed_reference(g, kinds, pp, pa, t, q, z, False, cmd, cmd_dot, mz, zf)
    tau0, tau1, rhs = ws.tau, np.empty(ka), np.empty(ka)
    if not exact_torque(ws.Q, ws.Bs, ws.CD, z, cmd, cmd_dot, r.km, act, tau0, ws.rhs):
        return False
    for a in range(ka):
        acc = 0.0
        for b in range(ka):
            acc += ws.Q[a, b] * mz[act[b]]
        rhs[a] = acc
    solve(ws.Bs, rhs, tau1)
    brakes = brake_binds(sigma_q, g[BRAKE])
    ids, ctrl = mot.actuators, mj.ctrl
    if (
        cruise_before(g, _f64(r.acc, SLIP_LEN), r.has_platform, t)
        and g[JUMP] == 0.0
        and not brakes
        and cruise_room(g, tau0)
    ):
        start_step(g, t, 0.0)
        for a in range(ka):
            ctrl[ids[a]] = tau0[a]
        return True
    # the step's limits along the torque line (TractionLimits.begin)
    ncon = _count(d, o.ncon)
    if ncon > nd.cap:
        return False  # more contacts than the workspace holds: the step stops at CONTACTS
    geom, adr, dim, frame, friction = work[0], work[1], work[2], work[3], work[4]
    _contacts(d, o, ncon, geom, adr, dim, frame, friction)
    sel, mu = np.empty(3 * ncon, dtype=np.int64), np.empty(ncon)
    k = _rows(r, nd, ncon, geom, adr, dim, friction, sel, mu)
    active = k > 0 and r.elliptic
    f0, slope, f = np.zeros((k, 3)), np.zeros((k, 3)), np.empty((k, 3))
    rng = g[ROOM + ka : ROOM + 2 * ka]
    lim1, limc = np.empty(ka), np.empty(ka)
    for a in range(ka):
        lim1[a] = 1.0 * g[TORQUE_M] * rng[a]
        limc[a] = g[CRUISE_M] * g[TORQUE_M] * rng[a]
    nefc = _count(d, o.nefc)
    base = (active, m, d, o.mj_fwdActuation, o.mj_fwdAcceleration, o.mj_fwdConstraint,
            ctrl, _field(d, o.efc_force, nefc), ids, sel[: 3 * k], tau0, tau1)  # fmt: skip
    norm = np.empty(k)
    if active:
        _solve(base + (lim1, f0, slope, f0, mu[:k], norm, 1.0 * g[FRICTION_M], tau1), 0.0)  # noqa: RUF005 (numba)
    for i in range(k):
        norm[i] = mu[i] * max(abs(f0[i, 0]), 1e-9)
    exact = base + (lim1, f0, slope, f, mu[:k], norm, 1.0 * g[FRICTION_M], np.empty(ka))  # noqa: RUF005
    top = g[BRAKE]
    if brakes:  # learn how hard λ can brake
        g[BETA] = adapted_brake(g[BETA], top, evaluate(exact, -min(g[BETA], top)) <= 0.0)
    # λ̇'s bounds from where the robot will be once its lag decays (Governing._ahead)
    sigma_a = clock_sigma(g, kinds, pp, pa, t, lag_ahead(q, z, cmd, par[0].a2, par[0].a3, r.km))
    s_lam = clock_at(g, t)[1]
    lo, hi, brake, due = rate_limits(s_lam, g[LAM_MIN], g[RATE], g[DT], sigma_a, g[BETA], top)
    if due >= 0.0:
        g[JUMP] = due
    hold = min(max(0.0, lo), hi)
    if hold != 0.0 and active:  # the chord is exact at its ends
        evaluate(exact, hold)
    mfc = g[CRUISE_M] * g[FRICTION_M]
    grow = line_excess(tau0, tau1, limc, f0, slope, mu[:k], norm, mfc, active, hold) <= 0.0
    lam_dot = decide(exact, active, lo, hi, hold, brake, grow, SEARCH_ITERATIONS)
    start_step(g, t, lam_dot)
    for a in range(ka):
        ctrl[ids[a]] = tau0[a] + lam_dot * tau1[a]
    return True
