r"""The public law protocol: a law in the paper's chained coordinates, or in q.

**Chained laws** (:class:`ChainedLaw`, or a plain ``f(t, x) -> (u1, u2)``). ``x`` is the
part's chained state relative to its target, a float array of length n:

- platform (n = 3, paper eq. 20, :class:`~nhmm.kinematics.unicycle.PlatformChart`): with
  (x_r, y_r, θ_r) the pose in the target's frame, x = (θ_r, −x_r cos θ_r − y_r sin θ_r,
  −x_r sin θ_r + y_r cos θ_r); the inputs are u1 = ω, u2 = −v − ω x3;
- arm (n = 4, paper eq. 9, :class:`~nhmm.kinematics.ncs_arm.ArmChart`): z = (φ,
  a2 a3 tan θ1 / cos³θ2, a3 tan θ2, θ3) of the measured joints, shifted to the target z*
  by the flow of the drift field (:func:`~nhmm.kinematics.chained.shift_to_target`):
  x1 = z1 − z1*, x_i = z_i − Σ_{j=2..i} z_j* x1^{i−j} / (i−j)!, so ẋ1 = u1, ẋ2 = u2,
  ẋ_i = x_{i−1} u1 (the same chained form) and x = 0 exactly at the target; u = ν of eq. 9.

``t`` is the law's clock [s]: the run's time, or the governor's s (a governed run
re-times the law, ṡ = λ). nhmm maps (u1, u2) to ζr through the part's input map at the
measured q and derives ζ̇r along the motion: ζ̇r needs u̇ = ∂u/∂t + ∂u/∂x ẋ, ẋ the
chained rates the actual ζ gives. A law may give it (:meth:`ChainedLaw.du`); else nhmm
takes it by **complex step**: u̇ = Im u(t + ih, x + ih ẋ) / h, h = 1e-20, exact to
rounding (no subtraction; the O(h²) term is 1e-40 relative) when the law is written with
operations that extend to complex numbers (arithmetic, powers, NumPy's functions: np.cos,
not math.cos; no abs). Measured against the built-in laws' analytic ζ̇r: at most
3.2e-14 relative over 2000 random states, targets, gains and motions (platform and arm
Astolfi, circle tracking written with NumPy; ``tests/test_user_law.py`` holds 1e-9). A law
that cannot (a TypeError or a ComplexWarning from a real-only function, also in a branch
met later), or whose complex step disagrees with central differences at its first use
beyond their own error (abs drops the imaginary part), is differentiated by 4th-order
central differences instead (Richardson-extrapolated over the steps τ and τ/2; τ moves each
coordinate by at most 1e-3 of its size, and t by at most 1e-3 s), with a warning: rounding
ε|u|/τ dominates, measured at most 1.9e-9 relative on the same states (circle tracking
with math.cos), but the step crosses a jump or a singularity near it (Zhang–Hirschorn's
band edge, x1 → 0 in Astolfi's 1/x1): give ``du`` for such a law.

**Laws in q** (:class:`QLaw`, or :func:`q_law` around ``f(t, q) -> ζr``), for laws not
written in chained form (Zhang–Hirschorn, circle tracking): q is the part's
configuration (platform (x, y, θ); arm (θ1, θ2, θ3, φ)) and ζr its velocities (platform
(v, ω); arm (η1, η2)); ζ̇r = ∂ζr/∂t + ∂ζr/∂q G(q) ζ the same way (or :meth:`QLaw.dzeta`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from nhmm.control.base import PartController
from nhmm.control.derivative import Derivative, two_numbers
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chained import chained_rhs
from nhmm.kinematics.chart import ChainedChart, Vec

if TYPE_CHECKING:
    from nhmm.control.registry import PartSetup


class LawHooks:
    """The hooks a user's law may override, with their defaults (``y``: the law's
    argument, x in chained coordinates or q).
    """

    time_invariant: bool = False
    """True if the law depends on its state only (∂/∂t = 0: the governor skips it)."""

    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Called once, before the first evaluation of a run, with its start (t0, y0)."""

    def at_step(self, t: float, y: np.ndarray) -> bool:
        """Before each step, with the measured state: change mode or re-plan; True when the
        law changed (the run forgets its memo). Overriding it marks the law as re-planning.
        """
        return False

    def time_to_jump(self, t: float, y: np.ndarray) -> float:
        """Clock time [s] to the next jump of the law it can predict (the governor brakes
        ahead of it); inf when none.
        """
        return math.inf


class ChainedLaw(LawHooks):
    """A law in the part's chained coordinates (module doc); override :meth:`u`, and any
    hook of :class:`LawHooks` or :meth:`du` the law has.
    """

    def u(self, t: float, x: np.ndarray) -> tuple[float, float]:
        """Chained inputs (u1, u2) at the law's clock t [s] and chained state x, shape (n,)."""
        raise NotImplementedError(f"{type(self).__name__} must define u(t, x)")

    def __call__(self, t: float, x: np.ndarray) -> tuple[float, float]:
        """The law's (u1, u2) at time t and chained state x (:meth:`u`)."""
        return self.u(t, x)

    def du(self, t: float, x: np.ndarray, xdot: np.ndarray) -> tuple[float, float] | None:
        """u̇ = ∂u/∂t + ∂u/∂x ẋ along the chained rates ẋ, or None: nhmm differentiates."""
        return None

    def part_controller(self, chart: ChainedChart) -> PartController | None:
        """The law's own part controller on ``chart``, or None (a user's law): then nhmm runs
        it per step through a :class:`ChainedController`. A bundled law whose step is
        compiled returns its kernel part (:class:`nhmm.control.kernel_law.KernelLaw`).
        """
        return None


class QLaw(LawHooks):
    """A law in the part's configuration q (module doc); override :meth:`zeta`, and any
    hook of :class:`LawHooks` or :meth:`dzeta` the law has.
    """

    def zeta(self, t: float, q: np.ndarray) -> tuple[float, float]:
        """The part's reference velocities ζr at the law's clock t [s] and configuration q."""
        raise NotImplementedError(f"{type(self).__name__} must define zeta(t, q)")

    def __call__(self, t: float, q: np.ndarray) -> tuple[float, float]:
        """The law's ζr = (ζ1, ζ2) at time t and configuration q (:meth:`zeta`)."""
        return self.zeta(t, q)

    def dzeta(self, t: float, q: np.ndarray, qdot: np.ndarray) -> tuple[float, float] | None:
        """ζ̇r along q̇, or None: nhmm differentiates."""
        return None


@dataclass
class FunctionLaw(ChainedLaw):
    """A plain ``f(t, x) -> (u1, u2)`` as a :class:`ChainedLaw`."""

    f: Callable[[Any, Any], Any]
    time_invariant: bool = False

    def u(self, t: float, x: np.ndarray) -> tuple[float, float]:
        """The wrapped function's (u1, u2) at time t and chained state x."""
        return self.f(t, x)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({getattr(self.f, '__qualname__', self.f)!r})"


@dataclass
class FunctionQLaw(QLaw):
    """A plain ``f(t, q) -> ζr`` as a :class:`QLaw`."""

    f: Callable[[Any, Any], Any]
    time_invariant: bool = False

    def zeta(self, t: float, q: np.ndarray) -> tuple[float, float]:
        """The wrapped function's ζr at time t and configuration q."""
        return self.f(t, q)

    __repr__ = FunctionLaw.__repr__


def q_law(f: Callable[[Any, Any], Any], *, time_invariant: bool = False) -> QLaw:
    """``f(t, q) -> ζr`` (the part's velocities) as a law in q."""
    return FunctionQLaw(f, time_invariant)


def chained_law(f: Callable[[Any, Any], Any], *, time_invariant: bool = False) -> ChainedLaw:
    """``f(t, x) -> (u1, u2)`` as a chained law (a plain callable is taken so too; this
    says ``time_invariant``: u depends on x only).
    """
    return FunctionLaw(f, time_invariant)


@dataclass
class _LawController(PartController):
    """A user's law of one part through its chart: its hooks, and reset at the first call."""

    chart: ChainedChart
    law: Any
    _d: Derivative = field(init=False, repr=False)
    _started: bool = field(default=False, init=False, repr=False)

    def __post_init__(self) -> None:
        self._d = Derivative(self.law, repr(self.law), self.law.time_invariant)

    def _arg(self, q: Vec) -> np.ndarray:
        """The law's argument at q (x or q itself)."""
        raise NotImplementedError

    def _at(self, t: float, q: Vec) -> np.ndarray:
        y = self._arg(q)
        if not self._started:
            self._started = True
            self.law.reset(t, y.copy())
        return y

    @property
    def time_invariant(self) -> bool:  # type: ignore[override]
        return bool(self.law.time_invariant)

    @property
    def replans(self) -> bool:
        return type(self.law).at_step is not LawHooks.at_step

    def at_step(self, t: float, q: Vec) -> bool:
        return bool(self.law.at_step(t, self._at(t, q)))

    def time_to_jump(self, t: float, q: Vec) -> float:
        return float(self.law.time_to_jump(t, self._at(t, q)))

    def _value(self, t: float, y: np.ndarray) -> tuple[float, float]:
        a, b = two_numbers(self.law(t, y), repr(self.law))
        return float(a), float(b)


@dataclass
class ChainedController(_LawController):
    """A :class:`ChainedLaw` through the part's chart: ζr at the measured q (module doc)."""

    law: ChainedLaw

    def _arg(self, q: Vec) -> np.ndarray:
        return np.array(self.chart.to_chained(q), dtype=float)

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The part's ζr at q: the law's (u1, u2) through the chart."""
        return self.chart.zeta_from_inputs(q, self._value(t, self._at(t, q)))

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the part at q (ζ̇r from the law's ``du``, else by complex step)."""
        x = self._at(t, q)
        w = self._value(t, x)
        zr = self.chart.zeta_from_inputs(q, w)
        za = zr if zeta is None else zeta
        xdot = np.array(chained_rhs(x, self.chart.inputs_from_zeta(q, za)), dtype=float)
        wdot = self.law.du(t, x, xdot)
        if wdot is None:
            wdot = self._d(t, x, xdot)
        zrd = self.chart.zeta_from_inputs_dot(q, self.chart.qdot(q, za), w, wdot)
        return zr, zrd


@dataclass
class QController(_LawController):
    """A :class:`QLaw` of one part: ζr = law.zeta(t, q), ζ̇r along q̇ = G(q) ζ."""

    law: QLaw

    def _arg(self, q: Vec) -> np.ndarray:
        return np.array(q, dtype=float)

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The part's ζr at q: the law's value."""
        return self._value(t, self._at(t, q))

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the part at q (ζ̇r from the law's ``du``, else by complex step)."""
        qa = self._at(t, q)
        zr = self._value(t, qa)
        za = zr if zeta is None else zeta
        qdot = np.array(self.chart.qdot(qa, za), dtype=float)
        d = self.law.dzeta(t, qa, qdot)
        if d is None:
            d = self._d(t, qa, qdot)
        return zr, (float(d[0]), float(d[1]))


def as_part_controller(law: Any, setup: PartSetup) -> Any:
    """A part controller of ``law``: itself if it is one (has ``reference``); a
    :class:`ChainedLaw` or a plain callable through the part's chart; a :class:`QLaw`.

    Raises:
        ControllerSetupError: ``law`` is none of these.
    """
    if isinstance(law, PartController) or hasattr(law, "reference"):
        return law
    if isinstance(law, QLaw):
        return QController(setup.chart, law)
    if isinstance(law, ChainedLaw):
        return law.part_controller(setup.chart) or ChainedController(setup.chart, law)
    if callable(law):
        return ChainedController(setup.chart, FunctionLaw(law))
    raise ControllerSetupError(
        f"{setup.part} law {law!r}: expected f(t, x) -> (u1, u2), an nhmm.ChainedLaw, an "
        "nhmm.QLaw or a part controller"
    )


__all__ = [
    "ChainedController",
    "ChainedLaw",
    "FunctionLaw",
    "FunctionQLaw",
    "LawHooks",
    "QController",
    "QLaw",
    "as_part_controller",
    "chained_law",
    "q_law",
]
