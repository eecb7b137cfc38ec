"""The part controller of a compiled law: its array ``p`` and its calls into the table.

:class:`KernelPart` is what a bundled law object derives from when its step is in
:mod:`nhmm.control.law_kernels`; the table imports the laws' modules, so this module
imports the table only when a step runs.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any, ClassVar

import numpy as np

from nhmm.compiled import load
from nhmm.control import law_numbers
from nhmm.control.base import PartController
from nhmm.kinematics.chart import Vec
from nhmm.kinematics.chart_kernels import chart_head


def table() -> ModuleType:
    """:mod:`nhmm.control.law_kernels`, looked up when a step runs: the table imports every
    law's module, and those import this one.
    """
    return importlib.import_module("nhmm.control.law_kernels")


class KernelPart(PartController):
    """A part law run by the table of :mod:`nhmm.control.law_kernels`: ``kernel_kind`` and the array
    :attr:`p` (its chart head and numbers, set by the law at construction) are all a step
    needs, on every path.
    """

    kernel_kind: ClassVar[int]
    """The law's number in the table."""
    kernel_replans: ClassVar[bool] = False
    """Whether the law's ``at_step`` re-plans (in :func:`law_at_step`)."""
    p: np.ndarray
    """The law's chart head, numbers and state (module doc)."""

    def set_params(self, chart: Any, numbers: Vec) -> None:
        """Set :attr:`p` to ``chart``'s head and then ``numbers`` (also on a frozen law)."""
        p = np.concatenate([chart_head(chart), np.asarray(numbers, dtype=float)])
        object.__setattr__(self, "p", p)

    @property
    def replans(self) -> bool:
        """Whether the law re-plans from measurements (``kernel_replans``)."""
        return self.kernel_replans

    def compiled(self) -> tuple[int, np.ndarray] | None:
        """The law's number and its array (the same object: the native loop writes it)."""
        return self.kernel_kind, self.p

    def zeta_ref(self, t: float, q: Vec) -> tuple[float, float]:
        """The part's ζr at time t and configuration q."""
        return self.reference(t, q)[0]

    def reference(
        self, t: float, q: Vec, zeta: Vec | None = None
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """(ζr, ζ̇r) of the part at q, along ζ where given (else along q̇ = G ζr)."""
        fn, _, zr, zrd = self._entries()
        qa = q if isinstance(q, np.ndarray) else np.asarray(q, dtype=float)
        za = zr if zeta is None else (zeta if isinstance(zeta, np.ndarray) else np.array(zeta))
        if fn(self.kernel_kind, self.p, float(t), qa, za, zeta is not None, zr, zrd) != 0:
            self.raise_off_chart(np.asarray(qa, dtype=float))
        a, b = zr.tolist()
        c, d = zrd.tolist()
        return (a, b), (c, d)

    def at_step(self, t: float, q: Vec) -> bool:
        """Re-plan from the measured q (:func:`~nhmm.control.law_kernels.part_at_step`, and
        :meth:`plan` when it says a plan is due); True when ζr changed.
        """
        _, fn, _, _ = self._entries()
        qa = np.asarray(q, dtype=float)
        code = fn(self.kernel_kind, self.p, float(t), qa)
        if code == law_numbers.PLAN:
            return self.plan_due(float(t), qa)
        return code != 0

    def _entries(self) -> tuple[Any, Any, np.ndarray, np.ndarray]:
        """The step's and the re-planning's functions (compiled, or the table's Python, as
        the compiled path is chosen at the first call) and two scratch arrays for ζr, ζ̇r.
        """
        got = self.__dict__.get("_entry")
        if got is None:
            laws, k = table(), load("nhmm.control.kernels")
            step = laws.part_reference if k is None else k.part_law
            replan = laws.part_at_step if k is None else k.part_law_at_step
            got = (step, replan, np.zeros(2), np.zeros(2))
            object.__setattr__(self, "_entry", got)
        return got

    def plan_due(self, t: float, q: np.ndarray) -> bool:
        """Make the plan that :func:`~nhmm.control.law_kernels.part_at_step` said is due at
        (t, q) (:meth:`plan`); the check's outcome becomes CHANGED, or SAME if the plan
        left ζr as it was (``plan`` returned False). Returns whether ζr changed.
        """
        from nhmm.kinematics.chart_kernels import AT_CODE

        changed = self.plan(t, q) is not False
        self.p[AT_CODE] = 1.0 if changed else 0.0
        return changed

    def plan(self, t: float, q: np.ndarray) -> bool | None:
        """Write the new plan due at (t, q) into :attr:`p`: a law whose ``at_step`` returns
        PLAN defines it. Return False if ζr is as it was (e.g. a search that found nothing
        better); None or True: it changed.
        """
        raise NotImplementedError(f"{type(self).__name__} asked for a plan it does not make")

    def raise_off_chart(self, q: np.ndarray) -> None:
        """Raise the chart's :class:`~nhmm.errors.ChartError` for q (with its values)."""
        from nhmm.kinematics.ncs_arm import check_in_chart

        check_in_chart(float(q[0]), float(q[1]))
        raise AssertionError(f"the law's state {q.tolist()} is off its chart")
