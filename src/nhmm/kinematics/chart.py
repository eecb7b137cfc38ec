"""The interface shared by the platform's and the arm's chained-form charts.

A chart maps a part's configuration ``q`` to chained coordinates ``x`` taken
relative to the part's target (so the target is ``x = 0``), and maps the
part's auxiliary velocities ζ to the chained inputs ``w`` and back. Chained
controllers (Astolfi, NCS polynomial) are written once against this
interface and serve both parts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, TypeAlias

import numpy as np

Vec: TypeAlias = Sequence[float] | np.ndarray
"""A short real vector: a list, tuple or 1-D array."""


class ChainedChart(Protocol):
    """A (possibly local) diffeomorphism to chained form plus its input map."""

    @property
    def n(self) -> int:
        """Number of chained states."""
        ...

    def to_chained(self, q: Vec) -> list[float]:
        """Chained state ``x`` of configuration ``q`` (target at x = 0)."""
        ...

    def from_chained(self, x: Vec) -> list[float]:
        """Configuration ``q`` of the chained state ``x``."""
        ...

    def qdot(self, q: Vec, zeta: Vec) -> list[float]:
        """q̇ = G(q) ζ for this part."""
        ...

    def inputs_from_zeta(self, q: Vec, zeta: Vec) -> tuple[float, float]:
        """Chained inputs ``w`` produced by the part velocities ζ at ``q``."""
        ...

    def zeta_from_inputs(self, q: Vec, w: Vec) -> tuple[float, float]:
        """Part velocities ζ that produce the chained inputs ``w`` at ``q``."""
        ...

    def zeta_from_inputs_dot(self, q: Vec, qdot: Vec, w: Vec, wdot: Vec) -> tuple[float, float]:
        """Time derivative of :meth:`zeta_from_inputs` along (q̇, ẇ)."""
        ...
