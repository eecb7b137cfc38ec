# mypy: disable-error-code="call-arg, var-annotated"
"""The governor's cruise in compiled code (:meth:`.governor.governing.Governing.torque`'s
early return): λ = 1, the last measured step's friction use within the cruise margin and
|τ₀| within the cruise torque room, then λ̇ = 0 and the ungoverned torque.

Both the per-step compiled path (:meth:`.compiled.step_kernels.StepKernels.cruise`) and
the native loop (:func:`.kernels.robot_step`) call these functions on one float64 array
``g`` per robot (:data:`GOV_LEN` + motors entries): the clock (t₀, s₀, λ₀, λ̇) of
:class:`nhmm.control.retiming.Clock`, the friction limit, the resume flag of a step the
native loop handed to Python, and the torque room of each motor. It serves laws whose
``time_to_jump`` is inf by construction (no jump due, braking never matters) and that
depend on q only (s does not enter ζr): :meth:`.StepKernels.cruises` says which.
"""

from __future__ import annotations

import numba

from nhmm.plants.mujoco.compiled.arguments import SLIP_FIELDS

T0, S0, LAM0, LAM_DOT, FRICTION, RESUME = range(6)
"""The entries of ``g``: the clock, the cruise's friction limit, the resume flag."""
ROOM = 6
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
