"""A batch's compiled runs: robots run together on the native path, and their results.

:class:`NativeRun` runs a group of robots on the mujoco plant, each for its whole
duration in compiled code (:class:`nhmm.plants.mujoco.native.group.NativeGroup`: control
steps and logged instants, no Python in between), robot after robot, on ``threads``
threads that each take a share of the group and run free, and gives each its
:class:`~nhmm.result.RunResult`. It serves :func:`nhmm.run_batch.simulate_batch`; a
single run goes the same path through :meth:`nhmm.plants.base.Plant.run_steps`. The
results equal those of :func:`~nhmm.run.simulate` (``tests/test_batch.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from nhmm.control.base import RobotController
from nhmm.plants import applied_perturbation
from nhmm.plants.base import Plant
from nhmm.plants.mujoco.native.group import NativeGroup
from nhmm.result import RunResult
from nhmm.run_plan import check_state, failure_status
from nhmm.scenario import Scenario

PLANT = "mujoco"


@dataclass
class Robot:
    """One run of a group: its scenario, controller, started plant and steps."""

    sc: Scenario
    controller: RobotController
    plant: Plant
    dt: float
    log_every: int
    steps: int
    n_log: int


class NativeRun:
    """A group of robots of one model structure, control step and log step (module doc)."""

    def __init__(self, robots: list[Robot]) -> None:
        self.robots = robots
        r0 = robots[0]
        self.group = NativeGroup(
            [(r.plant, r.controller) for r in robots],
            [r.steps for r in robots],
            r0.dt,
            r0.log_every,
            max(r.n_log for r in robots),
        )

    def advance(self, until: int | None = None, threads: int = 1) -> None:
        """Run every robot on to control step ``until`` (default: its end), on ``threads``
        threads, each a share of the robots (:meth:`.NativeGroup.advance`).
        """
        self.group.advance(until, threads)

    def results(self, wall: float) -> list[RunResult]:
        """One result per robot (``wall``: each run's share of the group's wall time)."""
        return [self._result(j, r, wall) for j, r in enumerate(self.robots)]

    def _status(self, j: int, r: Robot) -> tuple[str, int]:
        g = self.group
        done = int(g.done[j])

        def check(row: int) -> None:
            t, q, z = (a[row, j] for a in g.logs[:3])
            check_state(float(t), q, z, bool(g.arm[j]))

        try:
            g.raise_failure(j, check)
        except Exception as err:  # the reference's own error for this status
            return failure_status(err, r.plant.t), max(done - g.failed_at_log(j), 0)
        return "ok", done

    def _result(self, j: int, r: Robot, wall: float) -> RunResult:
        status, steps = self._status(j, r)
        n = int(self.group.logged[j])
        t, q, z, zr, zrd, tau = (np.ascontiguousarray(a[:n, j]) for a in self.group.logs)
        extra: dict[str, Any] = {}
        slip = r.plant.slip_summary()
        if slip is not None:
            extra["slip"] = slip
        perturbation = applied_perturbation(r.sc, PLANT)
        if perturbation is not None:
            extra["perturbation"] = perturbation
        return RunResult(
            scenario=r.sc,
            plant=PLANT,
            duration_s=float(t[n - 1]) if n else 0.0,
            dt=r.dt,
            steps=steps,
            wall_s=wall,
            t=t,
            q=q,
            zeta=z,
            zeta_ref=zr,
            zeta_ref_dot=zrd,
            torque=tau,
            torque_names=list(r.plant.torques()),
            outcome=status,
            extra=extra,
        )
