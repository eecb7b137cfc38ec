# mypy: disable-error-code="call-arg, var-annotated"
"""The governor's cruise in compiled code (:meth:`.governor.governing.Governing.torque`'s
early return): λ = 1, the last measured step's friction use within the cruise margin and
|τ₀| within the cruise torque room, then λ̇ = 0 and the torque of the governed command at
λ = 1 (:func:`governed_reference`: each law at its own clock).

Both the per-step compiled path (:meth:`.compiled.step_kernels.StepKernels.cruise`) and
the native loop (:func:`.kernels.robot_step`) call these functions on one float64 array
``g`` per robot (:data:`GOV_LEN` + 2 × motors entries): the clock (t₀, s₀, λ₀, λ̇) of
:class:`nhmm.control.retiming.Clock`, the friction limit, the resume flag of a step the
native loop handed to Python, the governor's braking limit and jump flag, which parts are
on the clock and whether a law on it depends on s, what the rate choice of :mod:`.govern`
reads (β̂, λ_min, ρ, the margins, the control step), and each motor's cruise torque room
and range. It
serves laws whose ``time_to_jump`` is inf or in the law table
(:func:`nhmm.control.law_kernels.law_time_to_jump`):
:func:`.governor.cruising.why_not_cruising` says which. A step whose laws' check (each at
its clock) changed ζr or asks for a plan, or whose predicted jump is near enough for the
braking to matter, is not cruised (:func:`cruise_clear`). :func:`governed_reference` is
also what a governed robot's logged row holds (:func:`.loop.observe_one`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from nhmm.compiled import register_jitables
from nhmm.control.kernels import robot_reference
from nhmm.control.law_kernels import FIRST, SAME, part_time_to_jump
from nhmm.control.retiming import brake_binds
from nhmm.kinematics.chart_kernels import AT_CODE, AT_T
from nhmm.plants.mujoco.compiled.arguments import SLIP_FIELDS

register_jitables()  # the laws' arithmetic, before this module's kernels compile

T0, S0, LAM0, LAM_DOT, FRICTION, RESUME, BRAKE, JUMP, CLOCK, VARYING = range(10)
"""The entries of ``g``: the clock, the cruise's friction limit, the resume flag, the
governor's braking limit [1/s²] (``GovernorLimits.brake``), its ``jump_due`` flag, which
parts run on the clock s (:data:`ON_PLATFORM` | :data:`ON_ARM`) and whether a law on it
depends on s (1.0: ∂_sζr is taken apart, as :meth:`.GovernedController.terms` does)."""
BETA, LAM_MIN, RATE, TORQUE_M, FRICTION_M, CRUISE_M, DT, NATIVE = range(10, 18)
"""More entries of ``g``, for the rate choice in compiled code (:mod:`.govern`): β̂
(``GovernedController.brake_estimate``), λ_min and ρ (``GovernorLimits``), the torque,
friction and cruise margins (``Margins``), the control step [s] and whether the rate
choice runs in compiled code (1.0) or is handed to the Python governor (0.0)."""
ON_PLATFORM, ON_ARM = 1, 2
"""The bits of ``g[CLOCK]``: the platform's, the arm's law on the clock s."""
ROOM = 18
"""Where the motors' cruise torque room [N m] begins in ``g``; their ranges [N m] (the
smallest |ctrlrange| end, ``TractionLimits.range``) follow it."""
GOV_LEN = ROOM
"""Entries of ``g`` before the room (``g`` holds GOV_LEN + 2 × motors)."""
NO_GOV = np.zeros(0)
"""The governor array of an ungoverned robot (:func:`.compiled.kernels.control`)."""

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
def part_times(g, t):  # pragma: no cover - compiled
    """(t_platform, t_arm): the clock s for a part on it, else the run's time t."""
    s = clock_at(g, t)[0]
    c = int(g[CLOCK])
    return (s if c & ON_PLATFORM else t), (s if c & ON_ARM else t)


@_jit
def cruise_clear(g, kinds, pp, pa, t, q):  # pragma: no cover - compiled
    """No law's check at this step (each part at its own clock, :func:`part_times`)
    changed ζr or asks for a plan (its memo, :func:`.law_kernels.part_at_step`), the
    governor's ``jump_due`` is not set, and braking does not matter: σ, the least
    :func:`.law_kernels.part_time_to_jump` of the laws on the clock, at s and the measured
    q (8,), is inf or 2 brake σ >= 1 (:meth:`.GovernedController.brake_matters` in
    :meth:`.Governing._cruising`). False off a chart (the Python governor says why).
    """
    if g[JUMP] != 0.0:
        return False
    times = part_times(g, t)
    for j in range(2):
        p = pp if j == 0 else pa
        if kinds[j] >= FIRST and p[AT_T] == times[j] and p[AT_CODE] != SAME:
            return False
    sigma = clock_sigma(g, kinds, pp, pa, t, q)
    if math.isnan(sigma):  # off the chart
        return False
    return not brake_binds(sigma, g[BRAKE])


@_jit
def clock_sigma(g, kinds, pp, pa, t, q):  # pragma: no cover - compiled
    """σ: the least :func:`.law_kernels.part_time_to_jump` of the laws on the clock, each at
    its own clock and q (8,)'s rows (:meth:`.GovernedController.time_to_jump`); inf when
    none predicts a jump, NaN off a chart.
    """
    times = part_times(g, t)
    on = int(g[CLOCK])
    sigma = math.inf
    for j in range(2):
        kind = kinds[j]
        if kind < FIRST:  # hold, tracking, a plan in q: no jumps
            continue
        if not on & (ON_PLATFORM if j == 0 else ON_ARM):
            continue  # a part off the clock is not braked for
        p = pp if j == 0 else pa
        v = part_time_to_jump(kind, p, times[j], q[0:3] if j == 0 else q[3:8])
        if math.isnan(v):
            return v
        sigma = min(sigma, v)  # Python's min(out, v): out unless v < out
    return sigma


@_jit
def cruise_room(g, tau):  # pragma: no cover - compiled
    """Every |τ_i| within its cruise room (``np.all(np.abs(tau) <= room)``)."""
    for i in range(tau.shape[0]):
        if not abs(tau[i]) <= g[ROOM + i]:
            return False
    return True


@_jit
def start_step(g, t, lam_dot):  # pragma: no cover - compiled
    """Begin the control step at t with rate λ̇ (:meth:`.Clock.start_step`; the cruise's
    λ̇ = 0).
    """
    s, lam = clock_at(g, t)
    g[T0] = t
    g[S0] = s
    g[LAM0] = lam
    g[LAM_DOT] = lam_dot


@_jit
def governed_reference(g, kinds, pp, pa, t, q, z, rate, zr, zrd, mzr, zfix):  # pragma: no cover
    """The governed command at t along ζ (4,), at q (8,), into ``zr``, ``zrd``: the
    operations of :meth:`nhmm.control.governor.GovernedController.reference` (``rate``)
    or of its :meth:`~.GovernedController.line` (λ̇ = 0, the torque line's τ₀): each law
    at its own clock (:func:`part_times`), then ζf + λ ζr and ζ̇f + λ(λ ∂_sζr + (∂_sζr +
    ∂_qζr G ζ − ∂_sζr)) (+ λ̇ ζr), ζr, ∂_sζr zero on the rows off the clock, ∂_sζr the
    laws' ζ̇r at ζ = 0 when a law on the clock depends on s (``g[VARYING]``), else 0;
    ``mzr`` and ``zfix`` (4,) get ζr on the clock's rows and ζf
    (:meth:`~.GovernedController.terms`' first, :meth:`~.GovernedController.fixed`'s);
    empty arrays (a caller that needs neither: ``g[:0]``, no allocation) get nothing.
    Returns the laws' status (0, or CHART: nothing written).
    """
    lam = clock_at(g, t)[1]
    tp, ta = part_times(g, t)
    full = np.empty(4)
    r = robot_reference(kinds[0], pp, kinds[1], pa, tp, ta, q, z, True, zr, full)
    if r != 0:
        return r
    ds = np.zeros(4)
    if g[VARYING] != 0.0:
        robot_reference(kinds[0], pp, kinds[1], pa, tp, ta, q, np.zeros(4), True, np.empty(4), ds)
    on = int(g[CLOCK])
    every = on == ON_PLATFORM | ON_ARM  # Python's all_parts branch: ζf, ζ̇f are zeros
    for i in range(4):
        m = 1.0 if on & (ON_PLATFORM if i < 2 else ON_ARM) else 0.0
        if every:
            zf, zfd, mz, mds, mfull = 0.0, 0.0, zr[i], ds[i], full[i]
        else:
            zf, zfd = (1.0 - m) * zr[i], (1.0 - m) * full[i]
            mz, mfull = m * zr[i], m * full[i]
            mds = m * ds[i] if g[VARYING] != 0.0 else 0.0
        cmd_dot = zfd + lam * (lam * mds + (mfull - mds))
        zrd[i] = cmd_dot + g[LAM_DOT] * mz if rate else cmd_dot
        zr[i] = zf + lam * mz
        if mzr.shape[0] != 0:
            mzr[i], zfix[i] = mz, zf
    return 0
