"""How a study varies one scenario parameter (``[vary."<key>"]``): a grid axis, or a draw
from a distribution (see ``studies/README.md``).
"""

from __future__ import annotations

import math
from typing import Annotated, Any

import numpy as np
from pydantic import Field, model_validator

from nhmm.config_types import Rng, StrictNum
from nhmm.config_types import StrictModel as _Strict

NUMBER = Annotated[StrictNum, Rng(-1e6, 1e6)]

KINDS = ("values", "uniform", "loguniform", "normal", "ring", "uniform_each")
"""The ways a parameter varies (one per :class:`Vary`)."""


class Vary(_Strict):
    """How one parameter varies: exactly one of the keys."""

    values: Annotated[list[Any], Field(min_length=1, max_length=1000)] | None = Field(
        default=None, description="a grid axis: every value (numbers, or arrays)"
    )
    uniform: Annotated[list[NUMBER], Field(min_length=2, max_length=2)] | None = Field(
        default=None, description="[lo, hi]: drawn uniformly"
    )
    loguniform: (
        Annotated[list[Annotated[StrictNum, Rng(1e-300, 1e300)]], Field(min_length=2, max_length=2)]
        | None
    ) = Field(default=None, description="[lo, hi] > 0: log drawn uniformly")
    normal: Annotated[list[NUMBER], Field(min_length=2, max_length=2)] | None = Field(
        default=None, description="[mean, standard deviation]"
    )
    ring: (
        Annotated[list[Annotated[StrictNum, Rng(0.0, 1e3)]], Field(min_length=2, max_length=2)]
        | None
    ) = Field(
        default=None,
        description="[r_min, r_max] [m]: a platform pose [r cos α, r sin α, θ], r uniform, "
        "α and θ uniform on [−π, π)",
    )
    uniform_each: Annotated[list[NUMBER], Field(min_length=3, max_length=3)] | None = Field(
        default=None,
        description="[lo, hi, n]: an array of n values, each drawn uniformly (e.g. a start_deg)",
    )

    @model_validator(mode="after")
    def _one(self) -> Vary:
        given = [k for k in KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {KINDS} (got {given or 'none'})")
        for k in ("uniform", "loguniform", "ring", "uniform_each"):
            v = getattr(self, k)
            if v is not None and not v[0] <= v[1]:
                raise ValueError(f"{k} = {v}: need lo <= hi")
        if self.uniform_each is not None and self.uniform_each[2] not in range(1, 101):
            raise ValueError(f"uniform_each = {self.uniform_each}: n must be a whole 1 … 100")
        if self.normal is not None and self.normal[1] < 0:
            raise ValueError(f"normal = {self.normal}: the standard deviation must be >= 0")
        return self

    @property
    def is_grid(self) -> bool:
        """Whether this is a grid axis (``values``) rather than a draw."""
        return self.values is not None

    def draw(self, rng: np.random.Generator) -> Any:
        """One draw from ``rng``: a number, or a list (``uniform_each``, ``ring``)."""
        if self.uniform is not None:
            lo, hi = self.uniform
            return float(rng.uniform(lo, hi))
        if self.loguniform is not None:
            lo, hi = self.loguniform
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        if self.normal is not None:
            mean, sd = self.normal
            return float(rng.normal(mean, sd))
        if self.uniform_each is not None:
            lo, hi, n = self.uniform_each
            return [float(v) for v in rng.uniform(lo, hi, int(n))]
        assert self.ring is not None
        r_lo, r_hi = self.ring
        r = float(rng.uniform(r_lo, r_hi))
        alpha, theta = (float(v) for v in rng.uniform(-math.pi, math.pi, 2))
        return [r * math.cos(alpha), r * math.sin(alpha), theta]


__all__ = ["KINDS", "Vary"]
