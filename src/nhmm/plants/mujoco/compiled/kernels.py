r"""The mujoco plant's per-step arithmetic as numba kernels (the compiled path).

Each kernel does, over MuJoCo's arrays passed as views, what a reference module does
with NumPy calls; the plant calls them when :mod:`.step_kernels` could load numba:

- :func:`compensate`, :func:`measure_slip` (from :mod:`.contact_kernels`):
  :class:`.mujoco.rolling.RollingCompensator` (the J̇q̇ term of the rolling contacts) and
  :meth:`.mujoco.slip.SlipMeter.measure` (slip, friction-cone use, deflection and residual);
- :func:`admissible`: :meth:`.mujoco.configuration.Configuration.read_q` / ``read_zeta`` and
  :meth:`.mujoco.admissible.AdmissibleVelocities.G_and_Gdot` in one pass;
- :func:`starred`: :func:`nhmm.control.dynamic.starred_terms` after ``mj_fullM``, with
  ``qfrc_bias`` and M Ġζ for its ``mj_rne`` call;
- :func:`exact_torque`: :meth:`nhmm.control.dynamic.ExactLinearization.torque` (the 4×4
  solve by Gaussian elimination with partial pivoting, as LAPACK's ``gesv``);
- :func:`control`: all of a control step's arithmetic in one call, when the laws compile
  too (:mod:`nhmm.control.kernels`).

The kernels take arrays and numbers only (no MuJoCo objects), grouped by name
(:mod:`.arguments`): a model's parameters are one record packed once
(:func:`.arguments.pack`), a robot's arrays named tuples. Why numba: the step's work is
a few hundred flops on arrays of 29 dofs and 10 contacts, where each NumPy call costs
more than its arithmetic; a kernel call from
Python costs ≈ 0.2 µs plus 0.07 µs per array (measured), and ``nogil`` lets a batch of
robots run their kernels on threads. ``tests/test_compiled.py`` holds them to the
reference path at 1e-12.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from nhmm.control.kernels import robot_reference
from nhmm.plants.mujoco.compiled.arguments import Laws, MjViews, Motors, Workspace
from nhmm.plants.mujoco.compiled.contact_kernels import compensate, measure_slip  # noqa: F401 (re-exported)
from nhmm.plants.mujoco.compiled.dynamic_kernels import exact_torque, solve, starred
from nhmm.plants.mujoco.native.cruise import governed_reference

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _yaw(w, x, y, z):  # pragma: no cover - compiled
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


@_jit
def _quat2mat(qpos, a, R):  # pragma: no cover - compiled
    """mju_quat2Mat of qpos[a : a + 4] into R (3, 3)."""
    q0, q1, q2, q3 = qpos[a], qpos[a + 1], qpos[a + 2], qpos[a + 3]
    if q0 == 1.0 and q1 == 0.0 and q2 == 0.0 and q3 == 0.0:
        for i in range(3):
            for j in range(3):
                R[i, j] = 1.0 if i == j else 0.0
        return
    q00, q01, q02, q03 = q0 * q0, q0 * q1, q0 * q2, q0 * q3
    q11, q12, q13 = q1 * q1, q1 * q2, q1 * q3
    q22, q23, q33 = q2 * q2, q2 * q3, q3 * q3
    R[0, 0] = q00 + q11 - q22 - q33
    R[1, 1] = q00 - q11 + q22 - q33
    R[2, 2] = q00 - q11 - q22 + q33
    R[0, 1] = 2 * (q12 - q03)
    R[0, 2] = 2 * (q13 + q02)
    R[1, 0] = 2 * (q12 + q03)
    R[1, 2] = 2 * (q23 - q01)
    R[2, 0] = 2 * (q13 - q02)
    R[2, 1] = 2 * (q23 + q01)


@_jit
def read_qz(qpos, qvel, par, gear_wheels, q, z):  # pragma: no cover - compiled
    """Read q (8,) (θ2, θ3 at the gear wheels if ``gear_wheels``) and ζ (4,) from qpos, qvel
    as :class:`.mujoco.configuration.Configuration`, with the model's ``par``
    (:data:`.arguments.PARAMS`, shape (1,)); returns θ.
    """
    p = par[0]
    q[:] = 0.0
    z[:] = 0.0
    th = 0.0
    if p.platform:
        a = p.root_q
        w, x, y, qz = qpos[a + 3], qpos[a + 4], qpos[a + 5], qpos[a + 6]
        th = _yaw(w, x, y, qz)
        q[0], q[1], q[2] = qpos[a], qpos[a + 1], th
        b = p.root_v
        vx, vy, wx, wy, wz = qvel[b], qvel[b + 1], qvel[b + 3], qvel[b + 4], qvel[b + 5]
        z[0] = math.cos(th) * vx + math.sin(th) * vy
        z[1] = (
            2 * (x * qz - w * y) * wx + 2 * (y * qz + w * x) * wy + (1 - 2 * (x * x + y * y)) * wz
        )
    if p.arm:
        for i in range(3):
            q[3 + i] = qpos[p.joint_q[i]]
        q[6] = qpos[p.phi_q]
        q[7] = qpos[p.rho_q]
        if gear_wheels:
            q[4] = -p.a2 * qpos[p.sin_q[0]]
            q[5] = -p.a3 * qpos[p.sin_q[1]]
        z[2] = qvel[p.joint_v0]
        z[3] = qvel[p.eta2_rows[0]]
    return th


@_jit
def admissible(qpos, qvel, xmat, par, q, z, zg, G, gdz, R):  # pragma: no cover - compiled
    """Read q (8,) as the controller does (``par[0].gear_wheels``: θ2, θ3 at the gear
    wheels) and ζ (4,) from qpos, qvel, with G (nv, 4) and Ġζ (nv,) along ``zg`` (pass
    ``z`` itself for the ζ just read); R is scratch (2, 3, 3). The arguments are the
    fields of the same names of :class:`.arguments.MjViews` and
    :class:`.arguments.Workspace` (passed one by one: from Python each array costs
    ≈ 0.07 µs, and this kernel needs 10 of their 20).
    """
    p = par[0]
    G[:, :] = 0.0
    gdz[:] = 0.0
    th = read_qz(qpos, qvel, par, p.gear_wheels, q, z)
    plat, arm = p.platform, p.arm
    v, om, e1, e2 = zg[0], zg[1], zg[2], zg[3]
    if plat:
        a = p.root_q
        c, s = math.cos(th), math.sin(th)
        b = p.root_v
        G[b, 0], G[b + 1, 0] = c, s
        ch = p.chassis * 9
        G[b + 3, 1], G[b + 4, 1], G[b + 5, 1] = xmat[ch + 6], xmat[ch + 7], xmat[ch + 8]
        r = 0.5 * (p.wheel_r + qpos[a + 2])
        hb = p.half_track
        w0, w1 = p.wheel_v[0], p.wheel_v[1]
        G[w0, 0], G[w0, 1] = 1 / r, -hb / r
        G[w1, 0], G[w1, 1] = 1 / r, hb / r
        gdz[b], gdz[b + 1] = -v * om * s, v * om * c
    if arm:
        t1, t2 = qpos[p.joint_q[0]], qpos[p.joint_q[1]]
        c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
        f = np.empty(6)
        for g in range(2):  # (c_in, f_cos, f_sin) of gear 1, then gear 2
            rb = np.empty(3)
            rw = np.empty(3)
            for k in range(3):
                j = 3 * g + k
                half_pen = 0.5 * (qpos[p.slide_q[j]] - p.slide_gap[j])
                rb[k] = p.ball_r - half_pen
                rw[k] = p.gear_r - half_pen
            c_in = rw[0] / rb[0]
            f[3 * g] = c_in
            f[3 * g + 1] = rb[1] / rw[1] * c_in
            f[3 * g + 2] = rb[2] / rw[2] * c_in
        cin1, fc1, fs1, cin2, fc2, fs2 = f[0], f[1], f[2], f[3], f[4], f[5]
        a2, a3 = p.a2, p.a3
        rho2 = fc1 * c1
        G[p.joint_v0, 2] = 1.0
        e = p.eta2_rows
        G[e[0], 3] = 1.0
        G[e[1], 3] = fc1 * c1
        G[e[2], 3] = -fs1 * s1
        G[e[3], 3] = a2 * fs1 * s1
        G[e[4], 3] = rho2
        G[e[5], 3] = fc2 * c2 * rho2
        G[e[6], 3] = -fs2 * s2 * rho2
        G[e[7], 3] = a3 * fs2 * s2 * rho2
        _quat2mat(qpos, p.ball_q[0], R[0])
        _quat2mat(qpos, p.ball_q[1], R[1])
        b1, b2 = p.ball_v[0], p.ball_v[1]
        k2 = a2 * fs1 * s1
        k3 = cin2 * rho2
        for i in range(3):
            G[b1 + i, 2] = R[0, 0, i]
            G[b1 + i, 3] = -cin1 * R[0, 1, i]
            G[b2 + i, 3] = k2 * R[1, 0, i] - k3 * R[1, 1, i]
        t1d = e1
        t2d = a2 * fs1 * s1 * e2
        rho2d = -fc1 * s1 * t1d * e2
        gdz[e[1]] = -fc1 * s1 * t1d * e2
        gdz[e[2]] = -fs1 * c1 * t1d * e2
        gdz[e[3]] = a2 * fs1 * c1 * t1d * e2
        gdz[e[4]] = rho2d
        gdz[e[5]] = fc2 * (-s2 * t2d * rho2 * e2 + c2 * rho2d)
        gdz[e[6]] = -fs2 * (c2 * t2d * rho2 * e2 + s2 * rho2d)
        gdz[e[7]] = a3 * fs2 * (c2 * t2d * rho2 * e2 + s2 * rho2d)
        k4 = a2 * fs1 * c1 * t1d * e2
        k5 = cin2 * rho2d
        for i in range(3):
            gdz[b2 + i] = k4 * R[1, 0, i] - k5 * R[1, 1, i]


@_jit
def control(mj, par, ws, motors, laws, Km, t, gov):  # pragma: no cover - compiled
    """One control step of the exact linearization with compiled laws, after ``mj_step1``
    and ``mj_fullM`` (into ``ws.M``): q, ζ, G, Ġζ (:func:`admissible`); the laws' (ζr, ζ̇r)
    (:func:`nhmm.control.kernels.robot_reference`); the starred terms; τ written to
    ``mj.ctrl[motors.actuators]``.

    Args:
        mj: The robot's :class:`.arguments.MjViews`.
        par: The model's :data:`.arguments.PARAMS`, shape (1,).
        ws: Its :class:`.arguments.Workspace` (written).
        motors: Its :class:`.arguments.Motors`.
        laws: Its :class:`.arguments.Laws`.
        Km: The exact linearization's gain [1/s].
        t: Time [s].
        gov: A governed robot's governor array (:mod:`.native.cruise`), which cruises
            this step: its command at λ = 1 (:func:`.native.cruise.governed_reference`);
            empty for an ungoverned robot (the laws at t).

    Returns:
        0, 1 (the law's state is off the arm's chart) or 2 (τ singular or not finite);
        ``ctrl`` is untouched unless 0.
    """
    mj, ws, motors, laws = MjViews(*mj), Workspace(*ws), Motors(*motors), Laws(*laws)
    admissible(mj.qpos, mj.qvel, mj.xmat, par, ws.q, ws.z, ws.z, ws.G, ws.gdz, ws.R)
    q, z, zr, zrd = ws.q, ws.z, ws.zr, ws.zrd
    kinds = laws.kinds
    if gov.shape[0] == 0:
        r = robot_reference(kinds[0], laws.platform, kinds[1], laws.arm, t, t, q, z, True, zr, zrd)
    else:  # the governor's cruise: its line at λ = 1, λ̇ = 0 (τ₀ of Governing.torque)
        r = governed_reference(
            gov, kinds, laws.platform, laws.arm, t, q, z, False, zr, zrd, gov[:0], gov[:0]
        )
    if r != 0:
        return 1
    act, B = motors.act, motors.B
    starred(ws.M, mj.bias, ws.gdz, mj.passive, ws.G, act, B, ws.Q, ws.Bs, ws.CD, ws.tmp)
    if not exact_torque(ws.Q, ws.Bs, ws.CD, z, zr, zrd, Km, act, ws.tau, ws.rhs):
        return 2
    ids, ctrl, tau = motors.actuators, mj.ctrl, ws.tau
    for i in range(ids.shape[0]):
        ctrl[ids[i]] = tau[i]
    return 0


def warm() -> None:
    """Compile one kernel (or load it from numba's cache): a numba that cannot compile here
    fails at load, not in the middle of a run.
    """
    solve(np.eye(2), np.ones(2), np.zeros(2))
