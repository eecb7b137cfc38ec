"""Runs on the native path: robots that run on, each for its stretch, in one compiled call.

A :class:`NativeGroup` holds a group of started mujoco plants of one model structure,
control step and log step, with their controllers, the table of :mod:`.steps` and the
arrays their logged instants go to. :meth:`NativeGroup.advance` runs every robot on to a
control step (:func:`.loop.run_robots`: control steps and logged instants, no Python in
between), robot after robot, on threads that each take a share of the group. It serves
:meth:`nhmm.plants.base.Plant.run_steps` of one mujoco plant (:func:`run_natively`) and
:func:`nhmm.run_batch.simulate_batch` (many). Its results equal those of the Python loop
over the same kernels, bit for bit (``tests/test_compiled.py``, ``tests/test_batch.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, cast

import numpy as np

from nhmm.plants.mujoco.compiled.slip import LAST_LEN
from nhmm.plants.mujoco.governor.cruising import clock_in, clock_out
from nhmm.plants.mujoco.native.cruise import RESUME
from nhmm.plants.mujoco.native.steps import NativeSteps
from nhmm.plants.mujoco.stepper import StepPlant
from nhmm.state import ARM_Q, NQ, NZETA, PLATFORM_Q

if TYPE_CHECKING:
    from nhmm.control.base import RobotController
    from nhmm.control.governor import GovernedController
    from nhmm.plants.base import Plant, RunLog
    from nhmm.plants.mujoco.compiled.step_kernels import StepKernels

Logs = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""A group's logged rows: (t, q, ζ, ζr, ζ̇r, τ), each of shape (rows, robots, ...)."""


class NativeGroup:
    """Robots run together on the native path (module doc).

    A governed robot's steps that its governor does not cruise through run in compiled
    code too (:mod:`.govern`) while :attr:`rate_choice` is True; False hands each to the
    Python governor (:meth:`govern`), as before that kernel existed (tests compare them).

    Args:
        runs: Each robot's started plant and its controller; each plant must run its
            controller natively (:meth:`~nhmm.plants.base.Plant.why_not_native` is None).
        steps: Each robot's control steps in all.
        dt: The control step [s] (one for the group).
        log_every: Control steps between logged instants (one for the group).
        rows: Logged rows the arrays hold (the longest run's).
        logs: Where the rows go (:data:`Logs`); None: new arrays of NaN.
        record_every: Every ``record_every``-th row, also each robot's qpos and slip
            sample into :attr:`rec` (what a recorder draws a frame from); 0: none.
        gov_logs: Where each governed robot's logged (λ, s) go, shape (rows, 2); None:
            new arrays of NaN (:attr:`gov_logs`).
        gov_rates: Where each governed robot's logged λ̇ [1/s] go, shape (rows,); None:
            new arrays of NaN (:attr:`gov_rates`).
    """

    rate_choice: bool = True
    """Governed robots choose λ̇ in compiled code (class doc)."""

    def __init__(
        self,
        runs: Sequence[tuple[Plant, RobotController]],
        steps: Sequence[int],
        dt: float,
        log_every: int,
        rows: int,
        logs: Logs | None = None,
        record_every: int = 0,
        gov_logs: Sequence[np.ndarray | None] | None = None,
        gov_rates: Sequence[np.ndarray | None] | None = None,
    ) -> None:
        for plant, controller in runs:
            why = plant.why_not_native(controller)
            if why is not None:
                raise ValueError(f"the native path cannot run this {plant.name} run: {why}")
        self.plants = [cast(StepPlant, p) for p, _ in runs]
        self.controllers = [c for _, c in runs]
        native = NativeSteps.of(self.plants)
        assert native is not None  # why_not_native() saw it load
        self.native = native
        b, nu = len(runs), self.plants[0].model.nu
        nan = np.nan
        self.logs: Logs = logs or (
            np.full((rows, b), nan), np.full((rows, b, NQ), nan), np.full((rows, b, NZETA), nan),
            np.full((rows, b, NZETA), nan), np.full((rows, b, NZETA), nan),
            np.full((rows, b, nu), nan),
        )  # fmt: skip
        n_rec = rows // record_every + 1 if record_every else 0
        nq = self.plants[0].model.nq
        self.rec = (
            record_every,
            np.full((n_rec, b, nq), nan),
            np.full((n_rec, b, LAST_LEN), nan),
        )
        """Every ``record_every``-th logged row: qpos and the slip sample (for recorders)."""
        self.arm = np.array([p.index.has_arm for p in self.plants])
        self.steps = np.array(steps, dtype=np.int64)
        self.done = np.zeros(b, dtype=np.int64)
        """Control steps each robot has done."""
        self.logged = np.zeros(b, dtype=np.int64)
        """Rows each robot has logged."""
        self.k_sub = self.plants[0].substeps(dt)
        self.log_every = log_every
        self.dt = dt
        self.governed = [j for j, p in enumerate(self.plants) if _fast(p).governed]
        """The robots whose governor cruises natively (:mod:`..governor.cruising`)."""
        given, rates = gov_logs or [None] * b, gov_rates or [None] * b
        self.gov_logs: dict[int, np.ndarray] = {}
        """Each governed robot's logged (λ, s), shape (rows, 2)."""
        self.gov_rates: dict[int, np.ndarray] = {}
        """Each governed robot's logged λ̇ [1/s], shape (rows,)."""
        self._gov_rows: dict[int, np.ndarray] = {}
        """Each governed robot's rows as the native loop logs them: (λ, s, λ̇), (rows, 3)."""
        for j in self.governed:
            log, rate = given[j], rates[j]
            self.gov_logs[j] = np.full((rows, 2), nan) if log is None else log
            self.gov_rates[j] = np.full(rows, nan) if rate is None else rate
            self._gov_rows[j] = np.full((rows, 3), nan)
            native.govern_into(j, self._gov_rows[j])

    @staticmethod
    def key(plant: Plant, dt: float) -> tuple[int | float, ...]:
        """What the robots of one group share: the model's structure, the control step
        [s] and its physics steps (``plant`` runs natively: :meth:`Plant.why_not_native`).
        """
        p = cast(StepPlant, plant)
        m = p.model
        return (m.nq, m.nv, m.nu, m.nbody, m.ngeom, dt, p.substeps(dt))

    @property
    def finished(self) -> bool:
        """Every robot at its last step or stopped by a failure."""
        return bool(np.all((self.done >= self.steps) | (self.native.status != 0)))

    def advance(self, until: int | None = None, threads: int = 1) -> None:
        """Run every robot on to control step ``until`` (default: its last), on ``threads``
        threads, each a share of the robots.
        """
        stop = self.steps if until is None else np.minimum(self.steps, until)
        ids = np.arange(len(self.plants), dtype=np.int64)

        def run(chunk: np.ndarray) -> None:
            self.native.run(chunk, self.k_sub, stop, self.log_every, self.logs, self.rec,
                            self.arm, self.done, self.logged)  # fmt: skip

        codes = self.native.k
        while ids.size:
            first = {g: int(self.logged[g]) for g in self.governed}
            for g in self.governed:
                gov = cast("GovernedController", self.controllers[g])
                clock_in(
                    gov, _fast(self.plants[g]).gov_state, self.dt if self.rate_choice else None
                )
            chunks = [c for c in np.array_split(ids, threads) if c.size]
            try:
                if len(chunks) <= 1:
                    run(ids)
                else:
                    with ThreadPoolExecutor(len(chunks)) as pool:
                        list(pool.map(run, chunks))
            finally:
                for g in self.governed:
                    gov = cast("GovernedController", self.controllers[g])
                    clock_out(_fast(self.plants[g]).gov_state, gov)
                    self._gov_rows_out(g, first[g])
            ids = np.flatnonzero(
                (self.native.status == codes.REPLAN) | (self.native.status == codes.GOVERN)
            )
            for j in ids:
                if self.native.status[j] == codes.REPLAN:
                    self.plan_due(int(j))
                else:
                    self.govern(int(j))
                self.native.status[j] = codes.OK

    def _gov_rows_out(self, j: int, first: int) -> None:
        """Governed robot j's rows logged in a stretch (from row ``first``) into its (λ, s)
        and λ̇ logs.
        """
        end = int(self.logged[j])
        rows = self._gov_rows[j][first:end]
        self.gov_logs[j][first:end] = rows[:, :2]
        self.gov_rates[j][first:end] = rows[:, 2]

    def govern(self, j: int) -> None:
        """Robot j stopped in a governed step that needs Python (status ``GOVERN``, after
        mj_step1: a plan due, a law off its chart, or any step the governor does not cruise
        through with :attr:`rate_choice` off): the laws' check of the step in Python (the native
        loop made it at the same clock s: its outcome is memoized, a plan it asked for is
        made here, :meth:`.GovernedController.at_step`), then the Python governor sets
        ``ctrl`` (:func:`.reference.step.reference_torque`), and the step resumes natively.
        """
        from nhmm.plants.mujoco.reference.step import reference_torque

        gov = cast("GovernedController", self.controllers[j])
        if gov.replans:
            gov.at_step(self.plants[j].t, self.plants[j].q_feedback)
        reference_torque(self.plants[j], gov, gov, self.dt)
        _fast(self.plants[j]).gov_state[RESUME] = 1.0

    def plan_due(self, j: int) -> None:
        """Make the plans robot j's laws said are due before its next step (status
        ``REPLAN``): :meth:`~nhmm.control.kernel_part.KernelPart.plan_due` in Python, at
        the plant's time and measured q.
        """
        from nhmm.control.kernel_part import KernelPart
        from nhmm.control.law_kernels import PLAN
        from nhmm.kinematics.chart_kernels import AT_CODE, AT_T

        plant, ctrl = self.plants[j], self.controllers[j]
        t, q = float(plant.data.time), np.asarray(plant.q_feedback, dtype=float)
        for part, sl in ((ctrl.platform, PLATFORM_Q), (ctrl.arm, ARM_Q)):
            if isinstance(part, KernelPart) and part.p[AT_T] == t and part.p[AT_CODE] == PLAN:
                part.plan_due(t, q[sl])

    def failed_at_log(self, j: int) -> bool:
        """Whether robot j stopped at a logged instant (after its step: the step counts)."""
        return int(self.native.status[j]) in (self.native.k.LOG_STATE, self.native.k.LOG_CHART)

    def raise_failure(self, j: int, check: Callable[[int], None]) -> None:
        """Raise robot j's error, the reference code's own; nothing while it runs on.

        Args:
            j: The robot.
            check: The run's state check of a logged row (raises for a bad state: the
                native loop stops at a row that fails the same test).
        """
        code, k = int(self.native.status[j]), self.native.k
        if code == k.OK:
            return
        if code == k.LOG_STATE:
            check(int(self.logged[j]) - 1)
        self.native.fail(j, self.plants[j], self.controllers[j])
        raise AssertionError(f"native status {code} without its error")


def _fast(plant: StepPlant) -> StepKernels:
    """The plant's compiled path (a plant on the native path has one)."""
    fast = plant.step_kernels
    assert fast is not None
    return fast


def run_natively(
    plant: StepPlant, controller: RobotController, n: int, log: RunLog, dt: float
) -> None:
    """:meth:`~nhmm.plants.base.Plant.run_steps` of one plant on the native path: ``n``
    control steps in one compiled call, the logged rows written into ``log``'s arrays
    (the start's too, on the run's first call), then ``log.written``; a failure raises
    the error the Python loop raises, at the same step (``log.k``). A governed run's
    logged (λ, s) and λ̇ go to ``log.governor`` and ``log.governor_rate`` (the frames
    drawn from them carry the governor's signals, :meth:`.RecordingSession.write_logged`).
    """
    cached = plant.native_run
    if cached is None or cached[0] is not log:
        logs = cast(Logs, tuple(a[:, None] for a in (
            log.t, log.q, log.zeta, log.zeta_ref, log.zeta_ref_dot, log.torque)))  # fmt: skip
        group = NativeGroup(
            [(cast("Plant", plant), controller)],  # a mujoco plant is a Plant
            [np.iinfo(np.int64).max],
            dt,
            log.every,
            len(log.t),
            logs,
            log.record_every,
            [getattr(log, "governor", None)],
            [getattr(log, "governor_rate", None)],
        )
        plant.native_run = cached = (log, group)
    group = cached[1]
    group.done[0], group.logged[0] = log.k, log.rows
    group.native.restart(0, plant.unstable)
    try:
        group.advance(until=log.k + n)
    except BaseException:  # the Python governor raised in the step after those done
        _written(group, log, 0)
        log.k = int(group.done[0]) + 1
        raise
    bad_row = int(group.native.status[0]) == group.native.k.LOG_STATE
    _written(group, log, bad_row)
    done = int(group.done[0])
    log.k = done if group.native.status[0] == 0 or group.failed_at_log(0) else done + 1
    group.raise_failure(0, log.check)


def _written(group: NativeGroup, log: RunLog, bad_row: int) -> None:
    """The rows the stretch logged into ``log`` (:meth:`RunLog.written`)."""
    log.rows = int(group.logged[0])
    rec = group.rec
    log.written(log.rows - bad_row, (rec[1][:, 0], rec[2][:, 0]) if rec[0] else None)
