# mypy: disable-error-code="call-arg, var-annotated"
"""The governor's cruise in compiled code (:meth:`.governor.governing.Governing.torque`'s
early return): λ = 1, the last measured step's friction use within the cruise margin and
|τ₀| within the cruise torque room, then λ̇ = 0 and the ungoverned torque.

Both the per-step compiled path (:meth:`.compiled.step_kernels.StepKernels.cruise`) and
the native loop (:func:`.kernels.robot_step`) call these functions on one float64 array
``g`` per robot (:data:`GOV_LEN` + motors entries): the clock (t₀, s₀, λ₀, λ̇) of
:class:`nhmm.control.retiming.Clock`, the friction limit, the resume flag of a step the
native loop handed to Python, the governor's braking limit and jump flag, and the torque
room of each motor. It serves laws that depend on q only (s does not enter ζr) and whose
``time_to_jump`` is inf or in the law table (:func:`nhmm.control.law_kernels.law_time_to_jump`):
:func:`.governor.cruising.why_not_cruising` says which. A step whose laws' check (at the
clock s) changed ζr or asks for a plan, or whose predicted jump is near enough for the
braking to matter, is not cruised (:func:`cruise_clear`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from nhmm.compiled import register_jitables
from nhmm.control.law_kernels import FIRST, SAME, law_time_to_jump
from nhmm.kinematics.chart_kernels import AT_CODE, AT_T, to_chained
from nhmm.plants.mujoco.compiled.arguments import SLIP_FIELDS

register_jitables()  # the laws' arithmetic, before this module's kernels compile

T0, S0, LAM0, LAM_DOT, FRICTION, RESUME, BRAKE, JUMP = range(8)
"""The entries of ``g``: the clock, the cruise's friction limit, the resume flag, the
governor's braking limit [1/s²] (``GovernorLimits.brake``) and its ``jump_due`` flag."""
ROOM = 8
"""Where the motors' cruise torque room [N m] begins in ``g``."""
GOV_LEN = ROOM
"""Entries of ``g`` before the room (``g`` holds GOV_LEN + motors)."""

_WUSE, _GUSE, _SEEN = (SLIP_FIELDS.index(f) for f in ("last_wuse", "last_guse", "seen"))

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def clock_at(g, t):  # pragma: no cover - compiled
    """(s, λ) at time t [s]: :meth:`nhmm.control.retiming.Clock.at`, the same operations."""
    h = t - g[T0]
    return g[S0] + h * (g[LAM0] + 0.5 * g[LAM_DOT] * h), g[LAM0] + g[LAM_DOT] * h


@_jit
def cruise_before(g, acc, has_platform, t):  # pragma: no cover - compiled
    """λ(t) = 1 and the last measured step's friction use within the cruise margin
    (:meth:`.Governing._cruising`, for a law that predicts no jump; ``acc``: the slip
    meter's accumulators as floats, :data:`.compiled.arguments.SLIP`).
    """
    if clock_at(g, t)[1] < 1.0:
        return False
    seen = int(acc[_SEEN])
    elliptic_use = seen & 8 != 0
    has_wheel = seen & 1 != 0 and elliptic_use
    has_gear = seen & 2 != 0 and elliptic_use
    if not has_platform:
        use = acc[_GUSE] if has_gear else 1.0
    else:
        wheel = acc[_WUSE] if has_wheel else 1.0
        gear = acc[_GUSE] if has_gear else 0.0
        use = gear if gear > wheel else wheel  # Python's max(wheel, gear)
    return use <= g[FRICTION]


@_jit
def cruise_clear(g, kinds, pp, pa, t, q):  # pragma: no cover - compiled
    """No law's check at this step's clock s changed ζr or asks for a plan (its memo,
    :func:`.law_kernels.part_at_step`), the governor's ``jump_due`` is not set, and
    braking does not matter: σ, the laws' :func:`.law_kernels.law_time_to_jump` at s and
    the measured q (8,), is inf or 2 brake σ >= 1 (:meth:`.GovernedController.brake_matters`
    in :meth:`.Governing._cruising`). False off a chart (the Python governor says why).
    """
    if g[JUMP] != 0.0:
        return False
    s = clock_at(g, t)[0]
    sigma = math.inf
    for j in range(2):
        kind = kinds[j]
        if kind < FIRST:  # hold, tracking, a plan in q: no jumps
            continue
        p = pp if j == 0 else pa
        if p[AT_T] == s and p[AT_CODE] != SAME:
            return False
        x = np.empty(int(p[1]))
        if not to_chained(p, q[0:3] if j == 0 else q[3:8], x):
            return False
        v = law_time_to_jump(kind, p, s, x)
        sigma = min(sigma, v)  # Python's min(out, v): out unless v < out
    return not (math.isfinite(sigma) and 2.0 * g[BRAKE] * sigma < 1.0)


@_jit
def cruise_room(g, tau):  # pragma: no cover - compiled
    """Every |τ_i| within its cruise room (``np.all(np.abs(tau) <= room)``)."""
    for i in range(tau.shape[0]):
        if not abs(tau[i]) <= g[ROOM + i]:
            return False
    return True


@_jit
def start_cruise(g, t):  # pragma: no cover - compiled
    """Begin the control step at t with λ̇ = 0 (:meth:`.Clock.start_step`)."""
    s, lam = clock_at(g, t)
    g[T0] = t
    g[S0] = s
    g[LAM0] = lam
    g[LAM_DOT] = 0.0


@_jit
def governed_row(g, t, zr, zrd, out):  # pragma: no cover - compiled
    """What a governed run logs at t of the law's (ζr, ζ̇r) along ζ: the command λ ζr and
    its derivative λ(λ ∂_sζr + ∂_qζr G ζ) + λ̇ ζr with ∂_sζr = 0, in place, the operations
    of :meth:`nhmm.control.governor.GovernedController.reference`; (λ, s) into ``out``.
    """
    s, lam = clock_at(g, t)
    for i in range(zr.shape[0]):
        zrd[i] = (0.0 + lam * (lam * 0.0 + (zrd[i] - 0.0))) + g[LAM_DOT] * zr[i]
        zr[i] = 0.0 + lam * zr[i]
    out[0] = lam
    out[1] = s
