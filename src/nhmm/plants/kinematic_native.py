r"""The kinematic plant's native path: stretches of RK4 steps in one compiled call.

:func:`run_stretch` repeats :meth:`nhmm.plants.kinematic.KinematicPlant.step` (classical
RK4 of q̇ = G(q) ζr(t, q), the first and last stages one ulp inside the step, time k·dt)
and the run loop around it (:meth:`nhmm.plants.base.Plant.run_steps`: the laws'
re-planning before a step, a logged row every ``every``-th step) for a controller whose
both laws are compiled (:meth:`nhmm.control.base.RobotController.compiled_laws`). It calls
the same compiled functions the Python loop calls, in the same order:
:func:`nhmm.control.kernels.robot_reference` for ζr and, at a logged row, (ζr, ζ̇r) as
:meth:`nhmm.run_log.RunLogger.instant` logs them; :func:`nhmm.control.kernels.robot_at_step`
for the re-planning; :func:`nhmm.kinematics.robot.robot_qdot` for G(q) ζ.

It stops, and hands back to Python, where the Python loop does something the kernel does
not: a step whose plan is made in Python (``PLAN``) or whose law is off its chart
(:data:`STEP`: Python takes that step, making the plan or raising the error), and a row
that fails the state check or whose law is off its chart (:data:`ROW`: Python logs that
row, raising the error). A run that records from its rows (``write_rows`` False) stops at
each logged row too.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from nhmm.compiled import register_jitables
from nhmm.control.kernels import robot_at_step, robot_reference
from nhmm.control.law_numbers import PLAN
from nhmm.kinematics.robot import robot_qdot, state_ok

register_jitables()  # robot_qdot, state_ok, before the kernels below compile

OK, STEP, ROW = 0, 1, 2
"""What :func:`run_stretch` stopped at: its last step; before a step Python must take; at
a logged row Python must log (the step before it done)."""

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _rate(kp, pp, ka, pa, a2, a3, t, q, zeta, zr, zrd, out):  # pragma: no cover - compiled
    """q̇ = G(q) ζr(t, q) into ``out`` (8,); False if a law is off its chart, or an angle
    of q is infinite (where Python's ``math.cos`` raises, numba's gives NaN).
    """
    if math.isinf(q[2]) or math.isinf(q[3]) or math.isinf(q[4]):
        return False
    if robot_reference(kp, pp, ka, pa, t, t, q, zeta, False, zr, zrd) != 0:
        return False
    d = robot_qdot(q, zr[0], zr[1], zr[2], zr[3], a2, a3)
    for i in range(8):
        out[i] = d[i]
    return True


@_jit
def run_stretch(
    laws, a2, a3, dt, q, steps, n, every, replans, has_arm, write_rows, logs
):  # pragma: no cover - compiled
    """Up to ``n`` RK4 steps of ``dt`` [s] from q (8,, updated in place) (module doc).

    Args:
        laws: (kp, pp, ka, pa): the platform's and the arm's law numbers and arrays.
        a2: The gear ratio a2 [-].
        a3: The gear ratio a3 [-].
        dt: The step [s].
        q: The configuration (8,), advanced in place.
        steps: (the plant's steps, the run's steps ``log.k``) done before the stretch.
        n: The steps to take at most.
        every: Steps between logged rows (at run step k with k % every == 0).
        replans: Whether a law re-plans before each step (``robot_at_step``).
        has_arm: Whether the state check checks the arm's chart (True is at least as strict
            as the run's check: a row it stops at, Python logs and checks itself).
        write_rows: Write the logged rows into ``logs`` (else stop at each: ``ROW``).
        logs: (rows, t, q, ζ, ζr, ζ̇r): the row count so far (int64 (1,), updated) and
            the log's arrays.

    Returns:
        (status, steps taken): OK after ``n``; STEP before the step after those taken;
        ROW at the row of the last step taken (not written).
    """
    kp, pp, ka, pa = laws
    k_plant, k_log = steps
    rows, t_log, q_log, z_log, zr_log, zrd_log = logs
    k1, k2, k3, k4, qs = np.empty(8), np.empty(8), np.empty(8), np.empty(8), np.empty(8)
    zr, zrd, zeta = np.empty(4), np.empty(4), np.zeros(4)
    h2, h6 = 0.5 * dt, dt / 6.0
    for i in range(n):
        t = k_plant * dt
        if replans and robot_at_step(kp, pp, ka, pa, t, t, q) == PLAN:
            return STEP, i
        if not _rate(kp, pp, ka, pa, a2, a3, np.nextafter(t, np.inf), q, zeta, zr, zrd, k1):
            return STEP, i
        for j in range(8):
            qs[j] = q[j] + h2 * k1[j]
        if not _rate(kp, pp, ka, pa, a2, a3, t + h2, qs, zeta, zr, zrd, k2):
            return STEP, i
        for j in range(8):
            qs[j] = q[j] + h2 * k2[j]
        if not _rate(kp, pp, ka, pa, a2, a3, t + h2, qs, zeta, zr, zrd, k3):
            return STEP, i
        for j in range(8):
            qs[j] = q[j] + dt * k3[j]
        t4 = np.nextafter(t + dt, -np.inf)
        if not _rate(kp, pp, ka, pa, a2, a3, t4, qs, zeta, zr, zrd, k4):
            return STEP, i
        for j in range(8):
            q[j] = q[j] + h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        k_plant += 1
        k_log += 1
        if k_log % every != 0:
            continue
        if not write_rows:
            return ROW, i + 1
        t = k_plant * dt
        if robot_reference(kp, pp, ka, pa, t, t, q, zeta, False, zr, zrd) != 0:
            return ROW, i + 1
        if not state_ok(q, zr, has_arm):
            return ROW, i + 1
        r = rows[0]
        t_log[r] = t
        q_log[r, :] = q
        z_log[r, :] = zr
        zr_log[r, :] = zr
        zrd_log[r, :] = zrd
        rows[0] = r + 1
    return OK, n


def warm() -> None:
    """Compile the stretch (or load it from numba's cache): a numba that cannot compile
    here fails at load (:func:`nhmm.compiled.load`), not in the middle of a run.
    """
    from nhmm.control.law_numbers import HOLD

    z, q = np.zeros(1), np.zeros(8)
    logs = (np.zeros(1, dtype=np.int64), np.zeros(1), np.zeros((1, 8)), *[np.zeros((1, 4))] * 3)
    run_stretch((HOLD, z, HOLD, z), 1.0, 1.0, 1e-3, q, (0, 0), 1, 1, False, True, True, logs)
