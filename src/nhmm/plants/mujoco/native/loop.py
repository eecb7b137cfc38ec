# mypy: disable-error-code="call-arg, var-annotated"
"""Whole runs in compiled code: robots run on, control step after control step, with their
logged instants (:func:`run_robots`), over :func:`.kernels.robot_step`. The module
the native path loads (:mod:`.steps`): it re-exports the step kernel and its statuses.
"""

from __future__ import annotations

import numba
import numpy as np

from nhmm.compiled import register_jitables
from nhmm.control.kernels import robot_reference
from nhmm.kinematics.robot import state_ok
from nhmm.plants.mujoco.compiled.arguments import SLIP_LEN as ACC_LEN
from nhmm.plants.mujoco.compiled.kernels import read_qz
from nhmm.plants.mujoco.native.cruise import GOV_LEN, LAM_DOT, clock_at, governed_reference
from nhmm.plants.mujoco.native.kernels import (  # noqa: F401 (re-exported: statuses, steps)
    CHART,
    CONTACTS,
    DIVERGED,
    GOVERN,
    LOG_CHART,
    LOG_STATE,
    OK,
    REPLAN,
    SINGULAR,
    TIPPED,
    control_steps,
    robot_step,
    scratch,
)
from nhmm.plants.mujoco.native.layout import LAYOUT, ROBOT, SIZES
from nhmm.plants.mujoco.native.memory import _f64, _field, laws, params

register_jitables()  # state_ok, before the kernels below compile

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def observe_one(o, r, nd, qfb, zfb, t, q, z, zr, zrd, tau):  # pragma: no cover
    """What a run logs of the robot of table record ``r``: its time, q, ζ, the law's
    (ζr, ζ̇r) at the controller's q along ζ (a governed robot's: its command,
    :func:`.cruise.governed_reference`), and the motor torques; False if the law's state
    is off the arm's chart (ζr, ζ̇r are then not written).
    """
    d = r.d
    qpos, qvel = _field(d, o.qpos, nd.nq), _field(d, o.qvel, nd.nv)
    par = params(r)
    t[0] = _f64(d + o.time, 1)[0]
    read_qz(qpos, qvel, par, False, q, z)
    read_qz(qpos, qvel, par, par[0].gear_wheels, qfb, zfb)
    law = laws(r)
    force = _field(d, o.actuator_force, nd.nu)
    for i in range(nd.nu):
        tau[i] = force[i]
    kinds = law.kinds
    if r.governed:  # the command λ ζr and its derivative, each law at its own clock
        g = _f64(r.gov, GOV_LEN)
        ref = governed_reference(
            g, kinds, law.platform, law.arm, t[0], qfb, z, True, zr, zrd, g[:0], g[:0]
        )
        return ref == 0
    tt = t[0]
    return (
        robot_reference(kinds[0], law.platform, kinds[1], law.arm, tt, tt, qfb, z, True, zr, zrd)
        == 0
    )


@_jit
def run_robots(
    ids,
    layout,
    robots,
    sizes,
    k_sub,
    until,
    log_every,
    logs,
    rec,
    arm,
    status,
    t0s,
    done,
    logged,
):  # pragma: no cover - compiled
    """Run each robot of ``ids`` on from control step ``done[b]`` to ``until[b]``,
    logging every ``log_every`` steps into row k // log_every of ``logs`` = (t, q, ζ, ζr,
    ζ̇r, τ), each (rows, B, ...) (row 0 at the start), and every ``rec[0]``-th row also the
    robot's qpos and slip sample into ``rec[1]``, ``rec[2]`` (what a recorder draws a frame
    from; ``rec[0]`` = 0: none); a robot stops at its first failed
    step or log (``status[b]``: the step's codes, or :data:`LOG_CHART` /
    :data:`LOG_STATE` for its log). Robot after robot, each for its whole stretch (its data
    stays in the cache, as MuJoCo's rollout).
    """
    qfb = np.empty(8)
    zfb = np.empty(4)
    o, nd = layout[0], sizes[0]
    work = scratch(nd)
    for b in ids:
        if status[b] != OK:
            continue
        k = done[b]
        if k == 0 and logged[b] == 0:
            status[b] = _log(o, robots[b], nd, qfb, zfb, 0, b, logs, rec, logged, arm[b])
        while status[b] == OK and k < until[b]:
            status[b] = robot_step(o, robots[b], nd, k_sub, t0s, b, work)
            if status[b] != OK:
                break
            k += 1
            done[b] = k
            if k % log_every == 0:
                r = k // log_every
                status[b] = _log(o, robots[b], nd, qfb, zfb, r, b, logs, rec, logged, arm[b])


@_jit
def _log(o, row, nd, qfb, zfb, r, b, logs, rec, logged, arm):  # pragma: no cover - compiled
    """Log robot b at row r; its status: OK, LOG_CHART (not logged) or LOG_STATE (logged,
    as :func:`nhmm.run.simulate` logs the row before it checks it).
    """
    lt, lq, lz, lzr, lzrd, ltau = logs
    every, rec_qpos, rec_slip = rec
    if not observe_one(
        o, row, nd, qfb, zfb, lt[r, b : b + 1], lq[r, b], lz[r, b], lzr[r, b], lzrd[r, b],
        ltau[r, b],
    ):  # fmt: skip
        return LOG_CHART
    if row.governed:  # (λ, s, λ̇): λ̇ the rate of the step that ended here (the clock's)
        g = _f64(row.gov, GOV_LEN)
        s, lam = clock_at(g, lt[r, b])
        out = _f64(row.gov_log, 3 * r + 3)
        out[3 * r], out[3 * r + 1], out[3 * r + 2] = lam, s, g[LAM_DOT]
    logged[b] = r + 1
    if every > 0 and r % every == 0:
        j = r // every
        rec_qpos[j, b, :] = _field(row.d, o.qpos, nd.nq)
        acc = _f64(row.acc, ACC_LEN)
        rec_slip[j, b, :] = acc[ACC_LEN - rec_slip.shape[2] :]
    if not state_ok(lq[r, b], lz[r, b], arm):
        return LOG_STATE
    return OK


def warm() -> None:
    """Load the kernels from numba's cache (or compile them) before the first step."""
    ids = np.zeros(0, dtype=np.int64)
    layout, robots, sizes = np.zeros(1, LAYOUT), np.zeros(0, ROBOT), np.zeros(1, SIZES)
    control_steps(ids, layout, robots, sizes, 1, np.zeros(0, dtype=np.int64), np.zeros(0))
