r"""The mujoco plant's contact kernels (numba): the J̇q̇ compensation and the slip meter.

:func:`compensate` repeats :class:`.mujoco.rolling.RollingCompensator`, :func:`measure_slip`
:meth:`.mujoco.slip.SlipMeter.measure`, over the step's contact and constraint arrays; the rest
of the compiled path is in :mod:`.kernels` (which re-exports these two).

Their arguments have names (:mod:`.arguments`): :class:`.arguments.ContactArrays`,
:class:`.arguments.Compensator`, :class:`.arguments.Constraints` and
:class:`.arguments.SlipSetup` are named tuples (a caller from Python hands them over as
plain tuples in field order, named on entry), and the slip meter's accumulators are one
:data:`.arguments.SLIP` record, passed as a one-element array.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from nhmm.plants.mujoco.compiled.arguments import (
    Compensator,
    Constraints,
    ContactArrays,
    SlipSetup,
)

WHEEL, GEAR = 1, 2  # as nhmm.plants.mujoco.index

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def rolling_rows(con, mask, rows, key):  # pragma: no cover - compiled
    """The efc rows (adr + 1, adr + 2) of the usable contacts on a rolling body.

    Args:
        con: The contacts (:class:`ContactArrays`).
        mask: Per geom: whether it belongs to a rolling body.
        rows: Their rows out, shape (2 cap,).
        key: Their geom pairs out, shape (2 cap,).

    Returns:
        Their count.
    """
    geom, adr, dim = con.geom, con.adr, con.dim
    k = 0
    for i in range(con.ncon):
        a = adr[i]
        if dim[i] >= 3 and a >= 0 and (mask[geom[i, 0]] or mask[geom[i, 1]]):
            rows[2 * k] = a + 1
            rows[2 * k + 1] = a + 2
            key[2 * k] = geom[i, 0]
            key[2 * k + 1] = geom[i, 1]
            k += 1
    return k


@_jit
def compensate(con, efc_J, qvel, aref, inv_h, comp):  # pragma: no cover - compiled
    r"""Subtract (J_t − J_t^{prev}) q̇ / h from the rolling rows' ``aref``.

    Args:
        con: The contacts (:class:`ContactArrays`, a plain tuple from Python).
        efc_J: The constraint Jacobian, flat (nefc · nv,).
        qvel: q̇, shape (nv,).
        aref: The reference accelerations, shape (nefc,) (updated).
        inv_h: 1 / the physics step [1/s].
        comp: The compensator's memory (:class:`Compensator`, a plain tuple from Python;
            updated to this step's rows).
    """
    con, comp = ContactArrays(*con), Compensator(*comp)
    rows, key, prev_key, prevJ, state_i = comp.rows, comp.key, comp.prev_key, comp.prevJ, comp.state
    nv = qvel.shape[0]
    k = rolling_rows(con, comp.mask, rows, key)
    nr = 2 * k
    same = state_i[0] == k
    if same:
        for j in range(nr):
            if key[j] != prev_key[j]:
                same = False
                break
    for j in range(nr):
        row = rows[j]
        base = row * nv
        if same:
            acc = 0.0
            for c in range(nv):
                acc += (efc_J[base + c] - prevJ[j, c]) * qvel[c]
            aref[row] -= acc * inv_h
        for c in range(nv):
            prevJ[j, c] = efc_J[base + c]
        prev_key[j] = key[j]
    state_i[0] = k


@_jit
def _add(step, i, value):  # pragma: no cover - compiled
    """One value into a step's (peak, sum of squares, count) at step[i : i + 3]."""
    v = abs(value)
    if v > step[i]:
        step[i] = v
    step[i + 1] += value * value
    step[i + 2] += 1.0


@_jit
def _merge(peak, sq, n, step, j):  # pragma: no cover - compiled
    """An accumulator's (peak, sum of squares, count) with a step's at step[j : j + 3].

    As ``SlipStats.add``: the step's sum of squares added at once (the reference's rounding).
    """
    if step[j + 2] > 0:
        return max(peak, step[j]), sq + step[j + 1], n + step[j + 2]
    return peak, sq, n


@_jit
def measure_slip(con, efc, xmat, warn, setup, acc):  # pragma: no cover - compiled
    """Accumulate one step's slip metrics, as :meth:`.mujoco.slip.SlipMeter.measure` does.

    Args:
        con: The contacts (:class:`ContactArrays`, a plain tuple from Python).
        efc: The constraint arrays (:class:`Constraints`, a plain tuple from Python).
        xmat: The bodies' orientations, flat (nbody · 9,).
        warn: MuJoCo's warning counts (``mjData.warning.number``).
        setup: The meter's model facts (:class:`SlipSetup`, a plain tuple from Python).
        acc: The accumulators, a :data:`.arguments.SLIP` record as an array of shape (1,) (updated).

    Returns:
        For the plant's checks: the count of MuJoCo's diverged-state warnings
        ``warn[setup.unstable]`` and the cosine of the chassis' tilt.
    """
    con, efc, setup = ContactArrays(*con), Constraints(*efc), SlipSetup(*setup)
    geom, adr, dim, frame, part = con.geom, con.adr, con.dim, con.frame, setup.part
    efc_vel, elliptic, chassis = efc.vel, setup.elliptic, setup.chassis
    a = acc[0]
    res_sq = 0.0
    seen = 0
    if efc.ne > 0:
        dev = 0.0
        for r in range(efc.ne):
            res_sq += efc_vel[r] * efc_vel[r]
            p = abs(efc.pos[r])
            if p > dev:
                dev = p
        a.defl_max = max(a.defl_max, dev)
        a.last_defl = dev
        seen |= 4
    step = np.zeros(9)  # this step's (peak, Σv², n) of lateral, longitudinal, gear slip
    wuse = guse = 0.0
    # the reference visits the wheel contacts, then the gear contacts
    for label in (WHEEL, GEAR):
        for i in range(con.ncon):
            ad = adr[i]
            if not (dim[i] >= 3 and ad >= 0):
                continue
            lab = max(part[geom[i, 0]], part[geom[i, 1]])
            if lab != label:
                continue
            v0, v1, v2 = efc_vel[ad], efc_vel[ad + 1], efc_vel[ad + 2]
            res_sq += v0 * v0 + v1 * v1 + v2 * v2
            if label == WHEEL:
                seen |= 1
                vx = v1 * frame[i, 3] + v2 * frame[i, 6]
                vy = v1 * frame[i, 4] + v2 * frame[i, 7]
                vz = v1 * frame[i, 5] + v2 * frame[i, 8]
                c = chassis * 9
                la = vx * xmat[c + 1] + vy * xmat[c + 4] + vz * xmat[c + 7]
                lo = vx * xmat[c + 0] + vy * xmat[c + 3] + vz * xmat[c + 6]
                _add(step, 0, la)
                _add(step, 3, lo)
            else:
                seen |= 2
                _add(step, 6, math.hypot(v1, v2))
            if elliptic:
                f0, f1, f2 = efc.force[ad], efc.force[ad + 1], efc.force[ad + 2]
                use = math.hypot(f1, f2) / max(con.friction[i, 0] * f0, 1e-300)
                if label == WHEEL:
                    wuse = max(wuse, use)
                else:
                    guse = max(guse, use)
    a.lat_max, a.lat_sq, a.lat_n = _merge(a.lat_max, a.lat_sq, a.lat_n, step, 0)
    a.lon_max, a.lon_sq, a.lon_n = _merge(a.lon_max, a.lon_sq, a.lon_n, step, 3)
    a.gear_max, a.gear_sq, a.gear_n = _merge(a.gear_max, a.gear_sq, a.gear_n, step, 6)
    if seen & 1:
        a.last_lat, a.last_lon = step[0], step[3]
        if elliptic:
            a.last_wuse = wuse
            a.wuse_max = max(a.wuse_max, wuse)
    if seen & 2:
        a.last_gear = step[6]
        if elliptic:
            a.last_guse = guse
            a.guse_max = max(a.guse_max, guse)
    res = math.sqrt(res_sq)
    a.res_max = max(a.res_max, res)
    a.last_res = res
    a.seen = float(int(a.seen) | seen | (8 if elliptic else 0) | 16)
    count = 0
    for w in setup.unstable:
        count += warn[w]
    return count, xmat[chassis * 9 + 8]
