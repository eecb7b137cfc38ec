"""Exceptions and warnings of nhmm: one root, specific subclasses."""

from __future__ import annotations


class NhmmError(Exception):
    """Root of every error nhmm raises on purpose."""


class ChartError(NhmmError, ValueError):
    """A state lies outside the domain of a coordinate chart (e.g. |θ1| ≥ π/2)."""


class ControllerSetupError(NhmmError, ValueError):
    """A controller cannot be built with the given parameters (singular, unstable, unsafe)."""


class ScenarioError(NhmmError, ValueError):
    """A scenario file cannot be read or does not validate."""


class SimulationError(NhmmError, RuntimeError):
    """A run's state went bad: MuJoCo flagged a non-finite or huge qpos, qvel, qacc or ctrl
    (the message names which), or the logged state turned non-finite.
    """


class NhmmWarning(UserWarning):
    """Warnings nhmm emits (tests turn them into errors)."""


class NhmmDeprecationWarning(NhmmWarning, DeprecationWarning):
    """A name of nhmm's API that is going away (the message names its replacement)."""
