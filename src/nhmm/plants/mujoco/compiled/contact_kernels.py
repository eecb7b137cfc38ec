r"""The mujoco plant's contact kernels (numba): the J̇q̇ compensation and the slip meter.

:func:`compensate` repeats :class:`.mujoco.rolling.RollingCompensator`, :func:`measure_slip`
:meth:`.mujoco.slip.SlipMeter.measure`, over the step's contact and constraint arrays; the rest
of the compiled path is in :mod:`.kernels` (which re-exports these two).
"""

from __future__ import annotations

import math

import numba
import numpy as np

# ----- slip accumulators (measure_slip's acc) ------------------------------------------------
(
    S_LAT_MAX,
    S_LAT_SQ,
    S_LAT_N,
    S_LON_MAX,
    S_LON_SQ,
    S_LON_N,
    S_GEAR_MAX,
    S_GEAR_SQ,
    S_GEAR_N,
    S_RES_MAX,
    S_WUSE_MAX,
    S_GUSE_MAX,
    S_DEFL_MAX,
) = range(13)
(
    L_LAT,
    L_LON,
    L_GEAR,
    L_RES,
    L_WUSE,
    L_GUSE,
    L_DEFL,
) = range(13, 20)
S_SEEN = 20  # bits: 1 wheel rows seen, 2 gear rows, 4 equalities, 8 elliptic use, 16 measured
S_LEN = 21

WHEEL, GEAR = 1, 2  # as nhmm.plants.mujoco.index

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def rolling_rows(ncon, geom, adr, dim, mask, rows, key):  # pragma: no cover - compiled
    """The efc rows (adr + 1, adr + 2) of the usable contacts on a rolling body into
    ``rows`` and their geom pairs into ``key``; returns their count.
    """
    k = 0
    for i in range(ncon):
        a = adr[i]
        if dim[i] >= 3 and a >= 0 and (mask[geom[i, 0]] or mask[geom[i, 1]]):
            rows[2 * k] = a + 1
            rows[2 * k + 1] = a + 2
            key[2 * k] = geom[i, 0]
            key[2 * k + 1] = geom[i, 1]
            k += 1
    return k


@_jit
def compensate(
    ncon, geom, adr, dim, mask, efc_J, nv, qvel, aref, inv_h, state_i, rows, key, prev_key, prevJ
):  # pragma: no cover - compiled
    r"""Subtract (J_t − J_t^{prev}) q̇ / h from the rolling rows' ``aref`` (module doc).

    ``state_i[0]`` holds the previous step's row count, −1 for none; ``prev_key`` and
    ``prevJ`` its contact geoms and rows (updated here).
    """
    k = rolling_rows(ncon, geom, adr, dim, mask, rows, key)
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
def measure_slip(
    ncon,
    geom,
    adr,
    dim,
    friction,
    frame,
    part,
    efc_vel,
    efc_force,
    efc_pos,
    ne,
    xmat,
    chassis,
    elliptic,
    acc,
    warn,
    unstable,
):  # pragma: no cover - compiled
    """Accumulate one step's slip metrics into ``acc`` (the ``S_*`` / ``L_*`` slots), as
    :meth:`.mujoco.slip.SlipMeter.measure` does. Returns, for the plant's
    checks, the count of MuJoCo's warnings ``warn[unstable]`` (its diverged-state ones) and
    the cosine of the chassis' tilt.
    """
    res_sq = 0.0
    seen = 0
    if ne > 0:
        dev = 0.0
        for r in range(ne):
            res_sq += efc_vel[r] * efc_vel[r]
            p = abs(efc_pos[r])
            if p > dev:
                dev = p
        acc[S_DEFL_MAX] = max(acc[S_DEFL_MAX], dev)
        acc[L_DEFL] = dev
        seen |= 4
    step = np.zeros(9)  # this step's (peak, Σv², n) of lateral, longitudinal, gear slip
    wuse = guse = 0.0
    # the reference visits the wheel contacts, then the gear contacts
    for label in (WHEEL, GEAR):
        for i in range(ncon):
            a = adr[i]
            if not (dim[i] >= 3 and a >= 0):
                continue
            lab = max(part[geom[i, 0]], part[geom[i, 1]])
            if lab != label:
                continue
            v0, v1, v2 = efc_vel[a], efc_vel[a + 1], efc_vel[a + 2]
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
                f0, f1, f2 = efc_force[a], efc_force[a + 1], efc_force[a + 2]
                use = math.hypot(f1, f2) / max(friction[i, 0] * f0, 1e-300)
                if label == WHEEL:
                    wuse = max(wuse, use)
                else:
                    guse = max(guse, use)
    # as SlipStats.add: the step's sum of squares added at once (the reference's rounding)
    for j, slot in ((0, S_LAT_MAX), (3, S_LON_MAX), (6, S_GEAR_MAX)):
        if step[j + 2] > 0:
            acc[slot] = max(acc[slot], step[j])
            acc[slot + 1] += step[j + 1]
            acc[slot + 2] += step[j + 2]
    if seen & 1:
        acc[L_LAT], acc[L_LON] = step[0], step[3]
        if elliptic:
            acc[L_WUSE] = wuse
            acc[S_WUSE_MAX] = max(acc[S_WUSE_MAX], wuse)
    if seen & 2:
        acc[L_GEAR] = step[6]
        if elliptic:
            acc[L_GUSE] = guse
            acc[S_GUSE_MAX] = max(acc[S_GUSE_MAX], guse)
    res = math.sqrt(res_sq)
    acc[S_RES_MAX] = max(acc[S_RES_MAX], res)
    acc[L_RES] = res
    acc[S_SEEN] = float(int(acc[S_SEEN]) | seen | (8 if elliptic else 0) | 16)
    count = 0
    for w in unstable:
        count += warn[w]
    return count, xmat[chassis * 9 + 8]
