"""What a run logs: one row per logged instant, checked, and handed to the recorders.

:class:`RunLogger` is the :class:`~nhmm.plants.base.RunLog` that :func:`nhmm.run.simulate`
gives its plant's :meth:`~nhmm.plants.base.Plant.run_steps`: the Python loop calls
:meth:`RunLogger.instant` at each logged instant (it reads the plant, asks the law for
ζr, ζ̇r, checks the state and hands the row to the recordings); a plant that writes the
rows itself (the mujoco plant's native path) calls :meth:`RunLogger.check` on a row its
own check stopped at and :meth:`RunLogger.written` after each stretch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.governor import GovernedController
from nhmm.plants.base import Plant
from nhmm.run_plan import check_state
from nhmm.state import NQ, NZETA

if TYPE_CHECKING:
    from nhmm.recording.session import RecordingSession


class RunLogger:
    """The logged rows of one run (:class:`~nhmm.plants.base.RunLog`; module doc).

    Args:
        plant: The started plant.
        controller: The run's controller.
        rows: The rows the run logs at most.
        every: Control steps between logged instants.
        has_arm: Whether the robot has an arm (the state check's chart).
        session: The recordings the rows go to; None: none.
        per_frame: The recordings read the live plant at each of their frames (a viewer
            watches), so a plant that runs in stretches stops at each of them.
    """

    def __init__(
        self,
        plant: Plant,
        controller: RobotController,
        rows: int,
        every: int,
        has_arm: bool,
        session: RecordingSession | None,
        per_frame: bool,
    ) -> None:
        self.plant, self.controller, self.every, self.has_arm = plant, controller, every, has_arm
        self.session, self.per_frame = session, per_frame
        self.k = 0
        self.rows = 0
        self.t = np.full(rows, np.nan)
        self.q = np.full((rows, NQ), np.nan)
        self.zeta = np.full((rows, NZETA), np.nan)
        self.zeta_ref = np.full((rows, NZETA), np.nan)
        self.zeta_ref_dot = np.full((rows, NZETA), np.nan)
        self.torque_names = list(plant.torques())
        self.torque = np.full((rows, len(self.torque_names)), np.nan)
        gov = controller if isinstance(controller, GovernedController) else None
        self.gov = gov
        self.governor = np.full((rows if gov is not None else 0, 2), np.nan)
        """λ and the law's clock s at each logged instant (a governed run)."""
        self.governor_rate = np.full(rows if gov is not None else 0, np.nan)
        """λ̇ [1/s] at each logged instant: the rate of the control step that ended there."""
        self.record_every = session.every if session is not None and not per_frame else 0
        self.sent = 0
        """Recorded rows handed to the recordings by :meth:`written`."""

    def instant(self) -> None:
        """Log the plant's current instant as row :attr:`rows`, check it, record it."""
        plant, i = self.plant, self.rows
        t = plant.t
        # ζ̇r along the actual motion, as the dynamic controller sees it (ζ = ζr if kinematic)
        q, actual, q_feedback = plant.observe()
        zr, zrd = self.controller.reference(t, q_feedback, actual)
        self.t[i] = t
        self.q[i] = q
        self.zeta[i] = zr if actual is None else actual
        self.zeta_ref[i] = zr
        self.zeta_ref_dot[i] = zrd
        if self.torque_names:
            self.torque[i] = plant.torque_values()
        if self.gov is not None:
            s_now, lam_now = self.gov.clock.at(t)
            self.governor[i] = lam_now, s_now
            self.governor_rate[i] = self.gov.clock.lam_dot
        self.rows = i + 1
        self.check(i)
        if self.session is not None:
            self.session.write(i, t, q, self.zeta[i], zr, zrd)

    def check(self, row: int) -> None:
        """The state check of logged row ``row`` (:func:`nhmm.run_plan.check_state`)."""
        check_state(float(self.t[row]), self.q[row], self.zeta[row], self.has_arm)

    def written(self, rows: int, recorded: tuple[np.ndarray, np.ndarray] | None) -> None:
        """The plant wrote the rows before ``rows`` itself (the last checked); hand the
        recorded ones among them to the recordings: with ``recorded`` = (qpos, slip
        sample) of every :attr:`record_every`-th row, to be drawn on the writers' thread
        (:meth:`.RecordingSession.write_logged`; a governed run's with its logged λ, λ̇
        and s), else, per frame, the last row from the live plant.
        """
        session = self.session
        last = rows - 1
        if session is None or last < 0:
            return
        if recorded is None:
            if last % session.every == 0 and last // session.every >= self.sent:
                session.write(last, self.t[last], self.q[last], self.zeta[last],
                              self.zeta_ref[last], self.zeta_ref_dot[last])  # fmt: skip
                self.sent = last // session.every + 1
            return
        upto = last // session.every + 1
        if upto > self.sent:
            at = np.arange(self.sent, upto) * session.every
            data = {n: getattr(self, n)[at].copy() for n in
                    ("t", "q", "zeta", "zeta_ref", "zeta_ref_dot", "torque")}  # fmt: skip
            data["qpos"] = recorded[0][self.sent : upto].copy()
            data["slip"] = recorded[1][self.sent : upto].copy()
            if self.gov is not None:
                lam, s = self.governor[at].T
                data["governor"] = np.column_stack((lam, self.governor_rate[at], s))
            session.write_logged(data)
            self.sent = upto
