"""A bundled chained law whose step is compiled: :class:`KernelLaw` and its part controller.

A :class:`~nhmm.control.protocol.ChainedLaw` of the literature keeps, as an object, what
is not per-step arithmetic: its configuration, validation, plan and documentation. Its
step is ``@jitable`` functions in its module, a branch of
:mod:`nhmm.control.law_kernels` under ``kernel_kind``, reading the numbers
:meth:`KernelLaw.kernel_numbers` gives. :meth:`KernelLaw.part_controller` (what
:func:`~nhmm.control.protocol.as_part_controller` asks) builds a :class:`KernelChained` on
the part's chart, a :class:`~nhmm.control.kernel_part.KernelPart`: one array ``p``
(chart head, then the law's numbers and state) on every path, the native loop's too. A
subclass that overrides :meth:`~KernelLaw.u` or :meth:`~KernelLaw.du` is a user's law: it
keeps the per-step Python path.
"""

from __future__ import annotations

from functools import cached_property
from typing import ClassVar

import numpy as np

from nhmm.control.base import PartController
from nhmm.control.kernel_part import KernelPart, table
from nhmm.control.protocol import ChainedLaw
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chart import ChainedChart, Vec
from nhmm.kinematics.chart_kernels import AT_T


class KernelLaw(ChainedLaw):
    """A bundled chained law whose step is in :mod:`nhmm.control.law_kernels` (module doc).

    Called directly, :meth:`u` and :meth:`du` run the same kernels as Python, on the law's
    own array :attr:`p`: a head of n and the offset only (no chart), then its numbers.
    """

    kernel_kind: ClassVar[int]
    """The law's number (:mod:`nhmm.control.law_numbers`)."""
    kernel_replans: ClassVar[bool] = False
    """Whether its kernel's ``at_step`` re-plans (then it defines :meth:`kernel_plan`)."""
    n: int
    """Number of chained states."""

    def kernel_numbers(self) -> list[float]:
        """The law's numbers and state slots: ``p[p[2]:]`` of its kernel."""
        raise NotImplementedError(f"{type(self).__name__} gives no kernel numbers")

    def kernel_plan(self, p: np.ndarray, t: float, x: np.ndarray) -> None:
        """Write into ``p`` the plan its kernel's ``at_step`` said is due at (t, x)."""
        raise NotImplementedError(f"{type(self).__name__} makes no plan")

    def kernel_time_to_jump(self, p: np.ndarray, t: float, x: np.ndarray) -> float:
        """:meth:`~nhmm.control.protocol.LawHooks.time_to_jump` of the law whose numbers
        and state are ``p``: the table's :func:`~nhmm.control.law_kernels.law_time_to_jump`
        (inf for a law without a branch there). A subclass that overrides it predicts its
        jumps in Python (then :attr:`KernelChained.kernel_time_to_jump` is False).
        """
        return float(table().law_time_to_jump(self.kernel_kind, p, float(t), x))

    def time_to_jump(self, t: float, x: Vec) -> float:
        """Clock time [s] to the law's next jump (:meth:`kernel_time_to_jump` on :attr:`p`)."""
        return self.kernel_time_to_jump(self.p, t, np.asarray(x, dtype=float))

    def ready(self) -> None:
        """Raise if the law cannot be evaluated yet on its own (a plan not made); default
        nothing.
        """

    @cached_property
    def p(self) -> np.ndarray:
        """The law's own array: a head (NaN, n, 5, NaN, 0), then :meth:`kernel_numbers`."""
        return np.array([np.nan, self.n, 5.0, np.nan, 0.0, *self.kernel_numbers()])

    def u(self, t: float, x: Vec) -> tuple[float, float]:
        """(u1, u2) at time t [s] and chained state x: the law's kernel."""
        self.ready()
        return table().law_u(self.kernel_kind, self.p, float(t), np.asarray(x, dtype=float))

    def du(self, t: float, x: Vec, xdot: Vec) -> tuple[float, float]:
        """d(u1, u2)/dt along ẋ: the law's kernel."""
        self.ready()
        xa, xd = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
        return table().law_du(self.kernel_kind, self.p, float(t), xa, xd)

    def part_controller(self, chart: ChainedChart) -> PartController | None:
        """A :class:`KernelChained` on ``chart``; None if a subclass redefines u or du."""
        if type(self).u is not KernelLaw.u or type(self).du is not KernelLaw.du:
            return None
        return KernelChained(chart, self)


class KernelChained(KernelPart):
    """A :class:`KernelLaw` of one part through its chart, run by the table: the chart's
    head, then the law's numbers, in :attr:`p`; its hooks the law's.

    Args:
        chart: The part's chained chart.
        law: The law; ``law.n`` must equal ``chart.n``.
    """

    def __init__(self, chart: ChainedChart, law: KernelLaw) -> None:
        if law.n != chart.n:
            raise ControllerSetupError(f"{law!r} has n = {law.n}, its chart n = {chart.n}")
        self.chart, self.law = chart, law
        self.kernel_kind = law.kernel_kind  # type: ignore[misc]
        self.kernel_replans = law.kernel_replans  # type: ignore[misc]
        self.time_invariant = law.time_invariant  # type: ignore[misc]
        self.kernel_time_to_jump = type(law).kernel_time_to_jump is KernelLaw.kernel_time_to_jump
        """Whether the law's jumps are the table's (:meth:`KernelLaw.kernel_time_to_jump`
        not overridden): then the compiled paths predict them as :meth:`time_to_jump`."""
        self.set_params(chart, law.kernel_numbers())

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.law!r})"

    def _x(self, q: Vec) -> np.ndarray:
        return np.array(self.chart.to_chained(q), dtype=float)

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) at q (:meth:`KernelPart.reference`); a re-planning law's first use
        checks first (a plan made from the start, as the Python path's reset).
        """
        if self.kernel_replans and np.isnan(self.p[AT_T]):
            self.at_step(t, q)
        return super().reference(t, q, zeta)

    def plan(self, t: float, q: np.ndarray) -> None:
        """The law's plan at (t, q) into :attr:`p` (:meth:`KernelLaw.kernel_plan`)."""
        self.law.kernel_plan(self.p, t, self._x(q))

    def time_to_jump(self, t: float, q: Vec) -> float:
        """The law's :meth:`~nhmm.control.protocol.LawHooks.time_to_jump` at q's x."""
        return float(self.law.kernel_time_to_jump(self.p, t, self._x(q)))
