"""What a run produced: the logged arrays and the facts about the run."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from nhmm.errors import NhmmDeprecationWarning, NhmmError
from nhmm.reach import reached
from nhmm.reach import status as run_status
from nhmm.scenario import Scenario
from nhmm.state import Q_NAMES, ZETA_NAMES


@dataclass
class RunResult:
    """What a run produced: logged arrays (one row per logged instant) and facts.

    ``status`` says the same as summary.json's ``status`` (one vocabulary): ``"ok"`` (the
    run went its duration and every part reached its target), ``"target not reached: …"``
    (it went its duration; the parts that missed, with their final errors and tolerances),
    ``"error at t = …"`` or ``"interrupted at t = …"`` (it stopped early: see
    :attr:`completed`). :attr:`reached` says per part whether its target was reached.
    """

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
    outcome: str = "ok"
    """How the run ended: ``"ok"`` (it went its duration), or why it stopped early
    (``"error at t = …"``, ``"interrupted at t = …"``). ``status`` adds the targets."""
    extra: dict[str, Any] = field(default_factory=dict)
    governor: np.ndarray | None = None
    """Governed runs: λ and the law's clock s per logged instant, shape (N, 2)."""

    @property
    def completed(self) -> bool:
        """The run went its whole duration (it did not stop on an error or Ctrl-C)."""
        return self.outcome == "ok"

    @property
    def status(self) -> str:
        """summary.json's ``status``: the outcome, or, for a completed run whose parts did
        not all reach their targets, ``"target not reached: <key> = <final> > <tol>; …"``.
        """
        return run_status(self.outcome, self.final_errors if self.completed else {})

    @status.setter
    def status(self, value: str) -> None:
        """Set how the run ended (:attr:`outcome`); the targets are added when read."""
        self.outcome = value

    @cached_property
    def final_errors(self) -> dict[str, float]:
        """The errors to the targets at the last logged instant, by summary.json's
        ``errors`` keys (``platform_position_m`` [m], ``platform_heading_rad``,
        ``arm_max_joint_rad`` [rad]) of the parts the scenario has; empty with no log.
        """
        if len(self.t) == 0:
            return {}
        from nhmm.controllers import build_platform
        from nhmm.targets import errors

        sc = self.scenario
        err = errors(sc, build_platform(sc), self.t[-1:], self.q[-1:])
        keys = ("platform_position_m", "platform_heading_rad", "arm_max_joint_rad")
        return {k: float(err[k][-1]) for k in keys if k in err}

    @cached_property
    def reached(self) -> dict[str, dict[str, Any]]:
        """Per part (``"platform"``, ``"arm"``): ``{"reached": bool, "tolerance": {key:
        tol}}``, summary.json's ``reached`` (:func:`nhmm.reach.reached` of
        :attr:`final_errors`).
        """
        return reached(self.final_errors)

    def arrays_by_name(self) -> dict[str, np.ndarray]:
        """The logged arrays by name, each shape (N,): ``t``; q as ``x``, ``y``, ``theta``,
        ``theta1`` .. ``rho`` (:data:`nhmm.state.Q_NAMES`); ζ as ``v`` .. ``eta2``; ζr as
        ``v_ref`` ..; ζ̇r as ``v_ref_dot`` ..; torques as ``torque.<actuator>`` [N m]; a
        governed run's λ and law clock as ``governor.lambda``, ``governor.clock_s`` [s].
        """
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

    def columns(self) -> dict[str, np.ndarray]:
        """Deprecated name of :meth:`arrays_by_name` (it returns arrays, not column names)."""
        warnings.warn(
            "RunResult.columns() is deprecated: it returns the arrays by name; use "
            "RunResult.arrays_by_name()",
            NhmmDeprecationWarning,
            stacklevel=2,
        )
        return self.arrays_by_name()

    def to_pandas(self) -> Any:
        """The logged arrays as a ``pandas.DataFrame`` indexed by ``t`` [s] (columns as
        :meth:`arrays_by_name`). Needs pandas: ``pip install 'nhmm[pandas]'``.
        """
        try:
            import pandas as pd
        except ImportError:
            raise NhmmError(
                "RunResult.to_pandas needs pandas, an optional extra: pip install 'nhmm[pandas]'"
            ) from None
        cols = self.arrays_by_name()
        return pd.DataFrame(cols).set_index("t")
