"""What a run produced: the logged arrays and the facts about the run."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nhmm.errors import NhmmError
from nhmm.scenario import Scenario
from nhmm.state import Q_NAMES, ZETA_NAMES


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
    governor: np.ndarray | None = None
    """Governed runs: λ and the law's clock s per logged instant, shape (N, 2)."""

    def columns(self) -> dict[str, np.ndarray]:
        """The logged arrays by name, each shape (N,): ``t``; q as ``x``, ``y``, ``theta``,
        ``theta1`` .. ``rho`` (:data:`nhmm.state.Q_NAMES`); ζ as ``v`` .. ``eta2``; ζr as
        ``v_ref`` ..; ζ̇r as ``v_ref_dot`` ..; torques as ``torque.<actuator>`` [N m]; a
        governed run's λ and law clock as ``governor.lambda``, ``governor.clock_s`` [s]."""
        out = {"t": self.t}
        out.update({n: self.q[:, i] for i, n in enumerate(Q_NAMES)})
        for arr, suffix in (
            (self.zeta, ""),
            (self.zeta_ref, "_ref"),
            (self.zeta_ref_dot, "_ref_dot"),
        ):
            out.update({n + suffix: arr[:, i] for i, n in enumerate(ZETA_NAMES)})
        if self.torque_names:
            out.update({f"torque.{n}": self.torque[:, i] for i, n in enumerate(self.torque_names)})
        if self.governor is not None:
            out["governor.lambda"] = self.governor[:, 0]
            out["governor.clock_s"] = self.governor[:, 1]
        return out

    def to_pandas(self) -> Any:
        """The logged arrays as a ``pandas.DataFrame`` indexed by ``t`` [s] (columns as
        :meth:`columns`). Needs pandas: ``pip install 'nhmm[pandas]'``."""
        try:
            import pandas as pd
        except ImportError:
            raise NhmmError(
                "RunResult.to_pandas needs pandas, an optional extra: pip install 'nhmm[pandas]'"
            ) from None
        cols = self.columns()
        return pd.DataFrame(cols).set_index("t")
