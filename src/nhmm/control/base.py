"""Kinematic controllers: the interface, a hold law, and the robot-level pair.

A part controller (platform or arm) maps time and the part's configuration
to the reference auxiliary velocities ζr of that part, and, given the
actual part velocities ζ, to ζ̇r = ∂ζr/∂t + ∂ζr/∂q · G(q) ζ (the derivative
along the actual motion, which is what the dynamic controller needs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from nhmm.kinematics.chart import ChainedChart, Vec
from nhmm.state import ARM_Q, ARM_ZETA, NZETA, PLATFORM_Q, PLATFORM_ZETA


class PartController:
    """A kinematic controller of one part (platform or arm): the base of every law object.

    A law defines :meth:`reference` (and may define a faster :meth:`zeta_ref`); the other
    hooks have defaults here, which a law overrides where it has them.
    """

    time_invariant: ClassVar[bool] = False
    """ζr depends on q only (∂ζr/∂t = 0; the governor skips computing it)."""

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """Reference velocities ζr of the part at time t [s] and part configuration q."""
        return self.reference(t, q)[0]

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r); ζ̇r along the actual part velocities ``zeta`` (ζr itself if None). ζ̇r
        must be affine in ``zeta`` (∂ζr/∂t + ∂ζr/∂q G ζ): the governor splits it.
        """
        raise NotImplementedError(f"{type(self).__name__} must define reference(t, q, zeta)")

    def at_step(self, t: float, q: Vec) -> bool:
        """Before each step, with the measured part configuration: re-plan or switch mode
        from measurements; True when ζr changed. The run loop calls it only for a law that
        :attr:`replans`.
        """
        return False

    @property
    def replans(self) -> bool:
        """Whether the law re-plans from measurements: it overrides :meth:`at_step`."""
        return type(self).at_step is not PartController.at_step

    def time_to_jump(self, t: float, q: Vec) -> float:
        """Clock time [s] to the next jump of ζr the law can predict, for the governor to
        brake ahead of it; inf when none.
        """
        return math.inf

    def compiled(self) -> tuple[int, np.ndarray] | None:
        """The law's (number, numbers) for :mod:`nhmm.control.kernels`; None: not compiled."""
        return None

    def events(self) -> dict[str, list[float]]:
        """The instants [s, on the clock :meth:`at_step` is given] of the law's discrete
        events so far, by name ending in ``_s`` (e.g. ``correction_start_s``; the names of
        the bundled laws are :data:`EVENT_NAMES`); empty for a law without events. A run
        writes them to summary.json's ``events`` and ``nhmm compare`` marks them.
        """
        return {}


EVENT_NAMES = {
    "plan_end_s": "the first plan ends",
    "switch_s": "the hand-over to the corrections starts",
    "correction_start_s": "a correction starts",
    "plan_start_s": "a new plan starts",
}
"""What each event of the bundled laws' :meth:`PartController.events` is (legend text)."""


def part_events(part: Any) -> dict[str, list[float]]:
    """:meth:`PartController.events` of ``part`` (none for a law outside the hierarchy)."""
    return part.events() if isinstance(part, PartController) else {}


def part_replans(part: Any) -> bool:
    """:attr:`PartController.replans` of ``part``, also for a law object that does not
    subclass :class:`PartController` (then: whether it has ``at_step``).
    """
    if isinstance(part, PartController):
        return part.replans
    return hasattr(part, "at_step")


def part_time_to_jump(part: Any, t: float, q: Vec) -> float:
    """:meth:`PartController.time_to_jump` of ``part`` (inf for a law without the hook)."""
    if isinstance(part, PartController) or hasattr(part, "time_to_jump"):
        return float(part.time_to_jump(t, q))
    return math.inf


def part_time_invariant(part: Any) -> bool:
    """:attr:`PartController.time_invariant` of ``part`` (False if it does not say)."""
    return bool(getattr(part, "time_invariant", False))


def part_compiled(part: Any) -> tuple[int, np.ndarray] | None:
    """:meth:`PartController.compiled` of ``part`` (None if it has no such hook)."""
    if isinstance(part, PartController) or hasattr(part, "compiled"):
        return part.compiled()
    return None


def inputs_reference(
    chart: ChainedChart, q: Vec, w: Vec, wdot: Vec, zeta: Vec | None = None
) -> tuple[tuple[float, float], tuple[float, float]]:
    """(ζr, ζ̇r) that realize chained inputs w (and their rate ẇ) at the measured q; ζ̇r along
    the actual part velocities ``zeta`` (ζr itself if None). For laws that give w as a
    function of time (open-loop segments).
    """
    zr = chart.zeta_from_inputs(q, w)
    za = zr if zeta is None else zeta
    return zr, chart.zeta_from_inputs_dot(q, chart.qdot(q, za), w, wdot)


@dataclass(frozen=True)
class Hold(PartController):
    """ζr = 0: the part stays where it is (used for a part a scenario does not drive)."""

    time_invariant: ClassVar[bool] = True
    """ζr depends on q only (∂ζr/∂t = 0; the governor skips computing it)."""

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """Hold still: ζr = 0."""
        return 0.0, 0.0

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """Hold still: ζr = 0 and ζ̇r = 0."""
        return (0.0, 0.0), (0.0, 0.0)

    def compiled(self) -> tuple[int, np.ndarray] | None:
        """The law's number for :mod:`nhmm.control.kernels`."""
        if type(self) is not Hold:  # a subclass may change the law: it is not compiled
            return None
        from nhmm.control.law_numbers import HOLD

        return HOLD, np.zeros(1)


@dataclass(frozen=True)
class RobotController:
    """The platform's and the arm's kinematic controllers side by side (G is block-diagonal)."""

    platform: PartController
    arm: PartController
    _last: list[object] = field(default_factory=lambda: [None, None], compare=False, repr=False)
    """The last :meth:`reference` call's arguments and result (the laws are pure functions of
    them, and a run asks twice at each logged instant: to log and to control)."""
    _hooks: list[tuple[Any, slice]] = field(init=False, compare=False, repr=False)
    """The parts' ``at_step`` hooks with their slice of q, looked up once."""
    _kernel: list[Any] = field(default_factory=list, compare=False, repr=False)
    """[] before the first call; then [None] (the reference path) or [kernel, kp, pp, ka, pa]
    when both parts' laws can be compiled (:mod:`nhmm.control.kernels`)."""

    def __post_init__(self) -> None:
        hooks = [
            (part.at_step, sl)
            for part, sl in ((self.platform, PLATFORM_Q), (self.arm, ARM_Q))
            if part_replans(part)
        ]
        object.__setattr__(self, "_hooks", hooks)

    @property
    def replans(self) -> bool:
        """Whether a part re-plans from measurements (has ``at_step``)."""
        return bool(self._hooks)

    def at_step(self, t: float, q: Vec) -> None:
        """Before each step, with the measured configuration: lets parts that re-plan from
        measurements (``at_step(t, q_part) -> bool``) do so; forgets the memo if one did.
        """
        changed = False
        for hook, sl in self._hooks:
            if hook(t, q[sl]):
                changed = True
        if changed:
            self.forget()

    def events(self) -> dict[str, dict[str, list[float]]]:
        """Per part that has any (``"platform"``, ``"arm"``), its law's
        :meth:`PartController.events`.
        """
        out = {name: part_events(p) for name, p in (("platform", self.platform), ("arm", self.arm))}
        return {name: ev for name, ev in out.items() if ev}

    @property
    def memoized(self) -> bool:
        """Whether a :meth:`reference` result is held for reuse (dropped on a re-plan)."""
        return self._last[0] is not None

    def forget(self) -> None:
        """Drop the memo (the next :meth:`reference` evaluates the laws)."""
        self._last[0] = None

    def zeta_ref(self, t: float, q: Vec) -> list[float]:
        """ζr of the whole robot, shape (4,), as a list."""
        return [
            *self.platform.zeta_ref(t, q[PLATFORM_Q]),
            *self.arm.zeta_ref(t, q[ARM_Q]),
        ]

    def reference(self, t: float, q: Vec, zeta: Vec | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ζr, ζ̇r) of the whole robot, each shape (4,); treat them as read-only."""
        key = (
            t,
            np.asarray(q, dtype=float).tobytes(),
            None if zeta is None else np.asarray(zeta, dtype=float).tobytes(),
        )
        if self._last[0] == key:
            return self._last[1]  # type: ignore[return-value]
        if not self._kernel:
            self._kernel[:] = self._compiled()
        if self._kernel[0] is not None:
            out = self._compiled_reference(t, q, zeta)
            if out is not None:
                self._last[0], self._last[1] = key, out
                return out
        zp = None if zeta is None else zeta[PLATFORM_ZETA]
        za = None if zeta is None else zeta[ARM_ZETA]
        (rp, dp) = self.platform.reference(t, q[PLATFORM_Q], zp)
        (ra, da) = self.arm.reference(t, q[ARM_Q], za)
        zr = np.empty(NZETA)
        zrd = np.empty(NZETA)
        zr[PLATFORM_ZETA], zr[ARM_ZETA] = rp, ra
        zrd[PLATFORM_ZETA], zrd[ARM_ZETA] = dp, da
        zr.flags.writeable = zrd.flags.writeable = False  # shared with the memo
        self._last[0], self._last[1] = key, (zr, zrd)
        return zr, zrd

    def compiled_laws(self) -> tuple[tuple[int, np.ndarray], tuple[int, np.ndarray]] | None:
        """The parts' (law number, numbers) for :mod:`nhmm.control.kernels`, if both laws
        can be compiled, neither re-plans in Python (a law of
        :mod:`nhmm.control.law_kernels` re-plans in its kernel), and the kernels load;
        else None. Only for this
        class itself: a subclass (the governor's re-timed controller) changes what the
        parts' laws give.
        """
        from nhmm.compiled import load

        if type(self) is not RobotController:
            return None

        parts = (self.platform, self.arm)
        laws = [part_compiled(part) for part in parts]
        if laws[0] is None or laws[1] is None:
            return None
        if any(part_replans(p) and not getattr(p, "kernel_replans", False) for p in parts):
            return None  # a part re-plans in Python (a compiled law re-plans in its kernel)
        if load("nhmm.control.kernels") is None:
            return None
        return laws[0], laws[1]

    def _compiled(self) -> list[Any]:
        """[kernel, kp, pp, ka, pa] if :meth:`compiled_laws`, else [None]."""
        laws = self.compiled_laws()
        if laws is None:
            return [None]
        from nhmm.compiled import load

        kernels = load("nhmm.control.kernels")
        assert kernels is not None  # compiled_laws() saw it load
        (kp, pp), (ka, pa) = laws
        return [kernels.robot_reference, kp, pp, ka, pa]

    def _compiled_reference(
        self, t: float, q: Vec, zeta: Vec | None
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The compiled (ζr, ζ̇r); None off the arm's chart (the reference code raises)."""
        fn, kp, pp, ka, pa = self._kernel
        zr = np.empty(NZETA)
        zrd = np.empty(NZETA)
        qa = np.asarray(q, dtype=float)
        za = qa[:NZETA] if zeta is None else np.asarray(zeta, dtype=float)
        if fn(kp, pp, ka, pa, float(t), float(t), qa, za, zeta is not None, zr, zrd) != 0:
            return None
        zr.flags.writeable = zrd.flags.writeable = False  # shared with the memo
        return zr, zrd
