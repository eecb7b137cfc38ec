"""The number types and base model of nhmm's TOML files (scenarios, studies, law configs).

Every number has a range the code can honour: extreme values (1e308, 5e-324) would
otherwise overflow, divide by zero or hang a run; ``scenarios/README.md`` lists them.
Law configs (next to their laws in :mod:`nhmm.control`) and :mod:`nhmm.scenario` share
these, so they live below both.
"""

from __future__ import annotations

from typing import Annotated, Any, TypeAlias

from pydantic import BaseModel, ConfigDict, Field, Strict

StrictNum = Annotated[float, Strict(), Field(allow_inf_nan=False)]
"""A strict finite float: an int is taken, a bool or a string is not."""


def Rng(lo: float, hi: float) -> Any:
    """The range of a number: [lo, hi]."""
    return Field(ge=lo, le=hi)


POSITION_M: TypeAlias = Annotated[StrictNum, Rng(-1e3, 1e3)]
"""Platform positions [m]: the floor the models carry is 20 m, a run may leave it."""
ANGLE_RAD: TypeAlias = Annotated[StrictNum, Rng(-100.0, 100.0)]
"""Unwrapped angles [rad] (headings, φ)."""
GAIN: TypeAlias = Annotated[StrictNum, Rng(1e-6, 1e6)]
"""Feedback gains: 1e-6 … 1e6 (in the key's own unit)."""


class StrictModel(BaseModel):
    """A section of a file: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class LawConfig(StrictModel):
    """The keys of a law's ``[platform.controller]`` / ``[arm.controller]`` table.

    Subclass it for a registered law (:func:`nhmm.law`) and declare the law's keys as
    pydantic fields with their ranges and ``description``s; ``kind`` is the registered
    name (checked by the registry).
    """

    kind: str = Field(description="the registered law's name (nhmm list --laws)")


__all__ = ["ANGLE_RAD", "GAIN", "POSITION_M", "LawConfig", "Rng", "StrictModel", "StrictNum"]
