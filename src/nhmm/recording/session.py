"""Open the recorders of a run, feed them frames, close them whatever happens."""

from __future__ import annotations

import hashlib
import platform
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from nhmm import __version__
from nhmm.control.base import RobotController
from nhmm.control.retiming import SIGNALS
from nhmm.errors import ScenarioError
from nhmm.model import Parts
from nhmm.plants.base import Plant
from nhmm.recording.frames import Frame, scene_geometry
from nhmm.recording.writer_thread import Recorder, WriterThread
from nhmm.scenario import Scenario
from nhmm.targets import errors as target_errors
from nhmm.targets import platform_target


@dataclass(frozen=True)
class RecordOptions:
    """What to record; None keeps the scenario's ``[record]`` value."""

    mcap: bool | None = None
    rrd: bool | None = None
    rate_hz: float | None = None
    view: str | None = None
    """Watch live: ``"rerun"`` (a Rerun viewer) or ``"mujoco"`` (MuJoCo's passive viewer)."""
    connect: str | None = None
    """With ``view="rerun"``: a running viewer's gRPC URL; None spawns one."""


def record_every(sc: Scenario, rate_hz: float, log_dt: float) -> int:
    """Record every k-th logged sample for the rate; refuse rates that are no whole divisor."""
    ratio = 1.0 / (rate_hz * log_dt)
    k = round(ratio)
    if k < 1 or abs(ratio - k) > 1e-6 * ratio:
        raise ScenarioError(
            f"scenario '{sc.name}': key 'record.rate_hz' = {rate_hz}: 1/rate_hz must be a whole "
            f"multiple of the logging interval {log_dt} s (rates allowed: {1 / log_dt:g} Hz / k)"
        )
    return k


class RecordingSession:
    """The recorders of one run and what they need (geometry, body poses, targets).

    The MCAP and Rerun writers run on a thread of their own (:mod:`.writer_thread`); the
    MuJoCo viewer, which shows the plant's live data, in the run's.
    """

    def __init__(
        self,
        sc: Scenario,
        plant: Plant,
        controller: RobotController,
        out_dir: Path | None,
        options: RecordOptions | None = None,
        *,
        log_dt: float | None = None,
    ) -> None:
        opts = options or RecordOptions()
        cfg = sc.record
        self.sc = sc
        self.plant = plant
        self.controller = controller
        log = log_dt or sc.integration.log_dt or sc.integration.dt
        self.every = record_every(sc, opts.rate_hz or cfg.rate_hz, log)
        want_mcap = (cfg.mcap if opts.mcap is None else opts.mcap) and out_dir is not None
        want_rrd = (cfg.rrd if opts.rrd is None else opts.rrd) and out_dir is not None
        self.recorders: list[Recorder] = []
        self.paths: list[Path] = []
        self.poser: Any = None
        """A model to pose a kinematic run's bodies (None: the plant has its own)."""
        self._scratch: mujoco.MjData | None = None
        """Data to pose bodies from logged qpos in (:meth:`write_logged`)."""
        if not (want_mcap or want_rrd or opts.view):
            return
        parts = Parts.of(sc.platform is not None, sc.arm is not None)
        robot = plant.robot_model
        if robot is None:  # a model only to pose the bodies of a kinematic run
            from nhmm.plants import posing_plant

            self.poser = posing_plant(sc)
            robot = self.poser.robot
        scene = scene_geometry(robot.model)
        xml = robot.xml
        meta = {
            "scenario": {"name": sc.name, "json": sc.model_dump_json()},
            "versions": {
                "nhmm": __version__,
                "mujoco": mujoco.__version__,
                "python": platform.python_version(),
                "platform": sys.platform,
            },
            "model": {"sha256": hashlib.sha256(xml.encode()).hexdigest(), "parts": parts.value},
            "run": {"plant": plant.name, "record_rate_hz": str(opts.rate_hz or cfg.rate_hz)},
        }
        if out_dir is not None:
            out_dir.mkdir(parents=True, exist_ok=True)
        hp, ha = sc.platform is not None, sc.arm is not None
        governed = hasattr(controller, "signals")  # a GovernedController: λ to record
        try:
            if want_mcap:
                from nhmm.recording.mcap_writer import McapRecorder

                assert out_dir is not None
                p = out_dir / "run.mcap"
                motors = list(plant.torques())
                self.recorders.append(
                    McapRecorder(
                        p,
                        scene,
                        meta,
                        has_platform=hp,
                        has_arm=ha,
                        motors=motors,
                        governed=governed,
                    )
                )
                self.paths.append(p)
            live = (opts.connect or "spawn") if opts.view == "rerun" else None
            if want_rrd or live:
                from nhmm.recording.rerun_writer import RerunRecorder

                rrd = out_dir / "run.rrd" if want_rrd and out_dir is not None else None
                props = {f"{k}.{kk}": vv for k, v in meta.items() for kk, vv in v.items()}
                self.recorders.append(
                    RerunRecorder(
                        rrd,
                        scene,
                        name=f"{sc.name}_{plant.name}",
                        properties=props,
                        has_platform=hp,
                        has_arm=ha,
                        live=live,
                        start=sc.platform.start[:2] if sc.platform is not None else (0.0, 0.0),
                        governed=governed,
                    )
                )
                if rrd is not None:
                    self.paths.append(rrd)
            if self.recorders:  # the file writers on a thread of their own
                self.recorders = [WriterThread(self.recorders)]
            if opts.view == "mujoco":  # the viewer shows the plant's own data: in step
                from nhmm.recording.mujoco_view import MujocoView

                self.recorders.append(MujocoView(plant, self.poser))
        except BaseException:
            self.close()
            raise

    def frame(
        self, t: float, q: np.ndarray, zeta: np.ndarray, zr: np.ndarray, zrd: np.ndarray
    ) -> Frame:
        """The frame the recorders draw at time t: poses, torques, slip and the logged values."""
        plant = self.plant
        poses = plant.body_poses() if self.poser is None else None
        xpos, xquat = poses if poses is not None else self.poser.pose(q)
        err = target_errors(self.sc, self.controller.platform, np.array([t]), q)
        errors = {k: float(v[0]) for k, v in err.items()}
        target = self._target(t)
        signals = getattr(self.controller, "signals", None)
        return Frame(
            t,
            q,
            zeta,
            zr,
            zrd,
            xpos,
            xquat,
            plant.torques(),
            errors,
            plant.slip_now(),
            signals(t) if signals is not None else {},
            target,
        )

    def _target(self, t: float) -> tuple[float, ...] | None:
        """The platform's target at t, for the frame (None without a platform)."""
        if self.sc.platform is None:
            return None
        return platform_target(self.sc, self.controller.platform, t)

    @property
    def from_log(self) -> bool:
        """Whether frames can be drawn from logged rows (:meth:`write_logged`): the file
        writers are on their thread and no viewer shows the plant's live data.
        """
        return bool(self.recorders) and all(isinstance(r, WriterThread) for r in self.recorders)

    def write_logged(self, rows: dict[str, np.ndarray]) -> None:
        """The frames of recorded rows of a native run (:mod:`nhmm.native_run`), drawn on
        the writers' thread: ``rows`` holds, per frame, ``t``, ``q``, ``zeta``,
        ``zeta_ref``, ``zeta_ref_dot``, ``torque`` (as logged), ``qpos`` (for the bodies'
        poses), ``slip`` (the slip meter's sample, :func:`.compiled_slip.slip_last`) and,
        for a governed run, ``governor``: (λ, λ̇, s) as logged, shape (frames, 3).
        """
        assert self.from_log and isinstance(self.recorders[0], WriterThread)
        self.recorders[0].write(lambda: self._frames_of(rows))

    def _frames_of(self, rows: dict[str, np.ndarray]) -> list[Frame]:
        from nhmm.plants.mujoco.compiled.slip import slip_last

        robot = self.plant.robot_model
        assert robot is not None
        m = robot.model
        if self._scratch is None:
            self._scratch = mujoco.MjData(m)
        d = self._scratch
        t, q = rows["t"], rows["q"]
        errs = target_errors(self.sc, self.controller.platform, t, q)
        names = list(self.plant.torques())
        gov = rows.get("governor")
        out = []
        for i in range(len(t)):
            d.qpos[:] = rows["qpos"][i]
            mujoco.mj_kinematics(m, d)
            ti = float(t[i])
            target = self._target(ti)
            out.append(
                Frame(
                    ti,
                    q[i],
                    rows["zeta"][i],
                    rows["zeta_ref"][i],
                    rows["zeta_ref_dot"][i],
                    d.xpos[1:].copy(),
                    d.xquat[1:].copy(),
                    dict(zip(names, rows["torque"][i].tolist(), strict=True)),
                    {k: float(v[i]) for k, v in errs.items()},
                    slip_last(rows["slip"][i]),
                    {} if gov is None else _signals(gov[i]),
                    target,
                )
            )
        return out

    def write(self, i_log: int, t: float, q: Any, zeta: Any, zr: Any, zrd: Any) -> None:
        """Hand logged row ``i_log`` to the recorders (every ``every``-th row)."""
        if not self.recorders or i_log % self.every:
            return
        f = self.frame(t, np.asarray(q), np.asarray(zeta), np.asarray(zr), np.asarray(zrd))
        for r in self.recorders:
            r.write(f)

    def close(self) -> None:
        """Close every recorder, then raise the first error any of them raised."""
        errors: list[BaseException] = []
        for r in self.recorders:
            try:
                r.close()
            except BaseException as err:  # close every file, report the first failure
                errors.append(err)
        self.recorders = []
        if errors:
            raise errors[0]


def _signals(row: np.ndarray) -> dict[str, float]:
    """A frame's governor signals from a logged (λ, λ̇, s), shape (3,)."""
    return dict(zip(SIGNALS, row.tolist(), strict=True))
