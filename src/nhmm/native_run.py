"""Runs whose every step is compiled: the native path's loop (:mod:`.native.steps`).

A :class:`NativeRun` runs a group of robots on the mujoco plant, each for its whole
duration in compiled code (:func:`~nhmm.plants.mujoco.native.kernels.run_robots`:
control steps and logged instants, no Python in between), robot after robot, on
``threads`` threads that each take a share of the group and run free. It serves
:func:`nhmm.run.simulate` (one robot, in stretches between progress updates) and
:func:`nhmm.run_batch.simulate_batch` (many). The results equal those of the Python
loop of :func:`~nhmm.run.simulate` over the same kernels, bit for bit.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.governor import GovernedController
from nhmm.plants import applied_perturbation
from nhmm.plants.mujoco.compiled.slip import LAST_LEN
from nhmm.plants.mujoco.native.steps import NativeSteps
from nhmm.plants.mujoco.plant import MujocoPlant
from nhmm.result import RunResult
from nhmm.run_plan import check_state, failure_status
from nhmm.scenario import Scenario
from nhmm.state import NQ, NZETA

PLANT = "mujoco"


@dataclass
class Robot:
    """One run of a group: its scenario, controller, started plant and steps."""

    sc: Scenario
    controller: RobotController
    plant: MujocoPlant
    dt: float
    log_every: int
    steps: int
    n_log: int


def native_capable(plant: Any, controller: RobotController) -> str | None:
    """Why a started run cannot run natively, or None if it can."""
    if not isinstance(plant, MujocoPlant) or plant.fast is None:
        return "the compiled path is off (NHMM_COMPILED=0) or cannot load"
    if isinstance(controller, GovernedController) and controller.limits is not None:
        return "it is governed (the governor's search runs in Python)"
    if plant.dynamic is None:
        return "its motors run the PI servo, not the exact linearization"
    if not plant.fast.fused(plant, controller) or plant.fast.native is None:
        return "a law is not compiled or re-plans, or the encoders are noisy or delayed"
    return None


class NativeRun:
    """A group of robots of one model structure, control step and log step (module doc)."""

    def __init__(self, robots: list[Robot], record_every: int = 0) -> None:
        self.robots = robots
        plants = [r.plant for r in robots]
        native = NativeSteps.of(plants)
        assert native is not None  # native_capable() saw it load
        self.native = native
        b = len(robots)
        rows = max(r.n_log for r in robots)
        nu = plants[0].model.nu
        self.logs = (
            np.full((rows, b), np.nan),
            np.full((rows, b, NQ), np.nan),
            np.full((rows, b, NZETA), np.nan),
            np.full((rows, b, NZETA), np.nan),
            np.full((rows, b, NZETA), np.nan),
            np.full((rows, b, nu), np.nan),
        )
        n_rec = rows // record_every + 1 if record_every else 0
        self.rec = (
            record_every,
            np.full((n_rec, b, plants[0].model.nq), np.nan),
            np.full((n_rec, b, LAST_LEN), np.nan),
        )
        """Every ``record_every``-th logged row: qpos and the slip sample (for recorders)."""
        self.arm = np.array([r.sc.arm is not None for r in robots])
        self.steps = np.array([r.steps for r in robots], dtype=np.int64)
        self.done = np.zeros(b, dtype=np.int64)
        self.logged = np.zeros(b, dtype=np.int64)
        self.k_sub = plants[0].substeps(robots[0].dt)
        self.log_every = robots[0].log_every
        self.wall = 0.0

    @property
    def finished(self) -> bool:
        return bool(np.all((self.done >= self.steps) | (self.native.status != 0)))

    def advance(self, until: int | None = None, threads: int = 1) -> None:
        """Run every robot on to control step ``until`` (default: its end), on ``threads``
        threads, each a share of the robots."""
        stop = self.steps if until is None else np.minimum(self.steps, until)
        ids = np.arange(len(self.robots), dtype=np.int64)

        def run(chunk: np.ndarray) -> None:
            self.native.run(chunk, self.k_sub, stop, self.log_every, self.logs, self.rec,
                            self.arm, self.done, self.logged)  # fmt: skip

        chunks = [c for c in np.array_split(ids, threads) if c.size]
        if len(chunks) <= 1:
            run(ids)
        else:
            with ThreadPoolExecutor(len(chunks)) as pool:
                list(pool.map(run, chunks))

    def results(self, wall: float) -> list[RunResult]:
        """One result per robot (``wall``: each run's share of the group's wall time)."""
        return [self._result(j, r, wall) for j, r in enumerate(self.robots)]

    def _status(self, j: int, r: Robot) -> tuple[str, int]:
        code, k = int(self.native.status[j]), self.native.k
        if code == k.OK:
            return "ok", int(self.done[j])
        try:
            if code == k.LOG_STATE:
                t, q, z = (a[self.logged[j] - 1, j] for a in self.logs[:3])
                check_state(float(t), q, z, bool(self.arm[j]))
            self.native.fail(j, r.plant, r.controller)
            raise AssertionError(f"native status {code} without its error")
        except Exception as err:  # the reference's own error for this status
            steps = int(self.done[j]) - (code in (k.LOG_STATE, k.LOG_CHART))
            return failure_status(err, r.plant.t), max(steps, 0)

    def _result(self, j: int, r: Robot, wall: float) -> RunResult:
        status, steps = self._status(j, r)
        n = int(self.logged[j])
        t, q, z, zr, zrd, tau = (np.ascontiguousarray(a[:n, j]) for a in self.logs)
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
