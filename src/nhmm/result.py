"""What a run produced: the logged arrays and the facts about the run."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nhmm.scenario import Scenario


@dataclass
class RunResult:
    """What a run produced: logged arrays (one row per logged instant) and facts."""

    scenario: Scenario
    plant: str
    duration_s: float
    dt: float
    steps: int
    wall_s: float
    t: np.ndarray
    q: np.ndarray
    zeta: np.ndarray
    zeta_ref: np.ndarray
    zeta_ref_dot: np.ndarray
    torque: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    """Motor torques [N m] per logged sample, shape (N, len(torque_names))."""
    torque_names: list[str] = field(default_factory=list)
    status: str = "ok"
    extra: dict[str, Any] = field(default_factory=dict)
