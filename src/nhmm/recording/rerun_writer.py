"""Rerun recording (``.rrd``): robot geometry, body poses on ``sim_time``, signals.

Geometry is logged once as static primitives under ``world/<body>/...`` in each body's
frame; body poses are ``Transform3D`` columns on the ``sim_time`` timeline; signals (ζ
vs ζr, joints, slip; the errors as log10 under ``signals/log10_errors/``) are scalar
columns under ``signals/``. Everything time-varying is buffered and sent with
``send_columns`` every ``flush_s`` of simulated time (2 s) or every :data:`FLUSH_WALL_S`
of wall time, whichever comes first, so recording costs a few array appends per frame,
a killed run loses at most 0.25 s of its wall time (``nhmm recover`` makes the cut file
complete again) and a live viewer is a quarter of a second behind at most. Each
``send_columns`` costs about as much as ten frames' appends: at 100 Hz, a 0.5 s flush
made the recorder 436 µs a frame of CPU time and a 2 s one 176 µs (medians of 5,
``benchmarks/recording_cost.py``); the buffer is flushed and the file closed in ``close()``
(called from ``finally``). Each signal keeps its own times: a signal that starts later
than the others (slip, from the first physics step on) is sent from its first value.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.recording.frames import Frame, SceneGeometry
from nhmm.recording.lean_rerun import import_rerun, restore_pandas_check
from nhmm.recording.rerun_layout import ZETA_COLORS, blueprint
from nhmm.recording.viewer_process import spawn_viewer
from nhmm.state import ZETA_NAMES


def _rgba(rgba: tuple[float, ...]) -> list[int]:
    return [round(255 * c) for c in rgba]


def _xyzw(wxyz: Any) -> list[float]:
    w, x, y, z = (float(v) for v in wxyz)
    return [x, y, z, w]


ERROR_SIGNALS = ("platform_position_m", "platform_heading_rad", "arm_max_joint_rad")
"""The errors plotted (summary.json's; the signed joint errors are in the MCAP)."""

LOG_FLOOR = 1e-16
"""Errors below this are logged as log10 = -16 (rounding leaves about 1e-16)."""

FLUSH_WALL_S = 0.25
"""Longest wall time [s] between two flushes (module doc)."""

TRAIL_POINTS = 4000
"""Most points of the chassis' drawn path: beyond it every other point is dropped (the
path is re-sent whole at each flush, so an unbounded one would grow the file with the
square of the run's length; 4000 points draw one lap of the 5 m circle 8 mm apart)."""


class RerunRecorder:
    """Writes one ``.rrd`` per run."""

    def __init__(
        self,
        path: Path | None,
        scene: SceneGeometry,
        *,
        name: str,
        properties: dict[str, str],
        has_platform: bool,
        has_arm: bool,
        flush_s: float = 2.0,
        live: str | None = None,
        start: Any = (0.0, 0.0),
        governed: bool = False,
    ) -> None:
        """Args: path: the ``.rrd`` to write (None: none); live: also stream the run as it
        goes to a Rerun viewer, ``"spawn"`` (start one) or its gRPC URL
        (``rerun+http://127.0.0.1:9876/proxy``); start: the platform's start (x, y) [m];
        governed: the run has a governor (its λ gets a plot).
        """
        rr = import_rerun()  # without pandas (.lean_rerun)
        self.rr = rr
        self.path = path
        self.scene = scene
        self.has_platform, self.has_arm = has_platform, has_arm
        self.flush_s = flush_s
        self._flushed_at = time.monotonic()
        self.rec = rr.RecordingStream("nhmm", recording_id=name)
        bp = blueprint(has_platform, has_arm, start, governed)
        sinks: list[Any] = [rr.FileSink(str(path))] if path is not None else []
        if live is not None:
            url = live
            if live == "spawn":
                port = free_port()
                spawn_viewer(port)
                url = f"rerun+http://127.0.0.1:{port}/proxy"
            sinks.append(rr.GrpcSink(url))
        self.rec.set_sinks(*sinks, default_blueprint=bp)
        self.rec.send_recording_name(name)
        for k, v in properties.items():
            self.rec.send_property(k, rr.AnyValues(value=v))
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._log_geometry()
        self._log_styles()
        self._trail: list[list[float]] = []
        """The chassis' path so far (x, y, z) [m], drawn as a line strip."""
        self._target: Any = None
        self._t: list[float] = []
        self._pos: list[np.ndarray] = []
        self._quat: list[np.ndarray] = []
        self._sig: dict[str, tuple[list[float], list[float]]] = {}
        """Per signal entity: (times [s], values) since the last flush."""
        self._zeta: list[np.ndarray] = []
        self._zeta_ref: list[np.ndarray] = []

    def _log_styles(self) -> None:
        """Series styles, once. ζ is two multi-series entities, ``signals/zeta/actual`` and
        ``signals/zeta/reference`` (v, ω, η1, η2 each): actual wide in full colour, the
        reference thin and pale in the same hue, so each pair reads at a glance.
        """
        rr = self.rr
        full = list(ZETA_COLORS.values())
        pale = [tuple(int(c + (255 - c) * 0.55) for c in rgb) for rgb in full]
        self.rec.log(
            "signals/zeta/actual",
            rr.SeriesLines(colors=full, widths=[2.5] * len(full), names=list(ZETA_COLORS)),
            static=True,
        )
        self.rec.log(
            "signals/zeta/reference",
            rr.SeriesLines(
                colors=pale, widths=[1.0] * len(pale), names=[f"{k} ref" for k in ZETA_COLORS]
            ),
            static=True,
        )

    def _log_geometry(self) -> None:
        rr = self.rr
        for body, shapes in self.scene.geoms.items():
            base = entity_of(body) if body in self.scene.bodies else "world/static"
            for g in shapes:
                path = f"{base}/{g.name.replace('/', '.')}"
                q = [_xyzw(g.quat_wxyz)]
                c = [_rgba(g.rgba)]
                sx, sy = g.size[0], g.size[1]
                hs = [list(g.half_sizes)]
                if g.kind in ("box", "plane"):
                    arch: Any = rr.Boxes3D(half_sizes=hs, centers=[g.pos], quaternions=q, colors=c)
                elif g.kind in ("sphere", "ellipsoid"):
                    arch = rr.Ellipsoids3D(
                        half_sizes=hs, centers=[g.pos], quaternions=q, colors=c, fill_mode="solid"
                    )
                elif g.kind == "cylinder":
                    arch = rr.Cylinders3D(
                        lengths=[2 * sy],
                        radii=[sx],
                        centers=[g.pos],
                        quaternions=q,
                        colors=c,
                        fill_mode="solid",
                    )
                else:  # capsule: MuJoCo's axis is z, rerun's capsule runs from its origin along +z
                    R = _quat_to_mat(g.quat_wxyz)
                    start = np.asarray(g.pos) - R[:, 2] * sy
                    arch = rr.Capsules3D(
                        lengths=[2 * sy], radii=[sx], translations=[start], quaternions=q, colors=c
                    )
                self.rec.log(path, arch, static=True)

    def write(self, f: Frame) -> None:
        """Buffer one frame (sent at the next :meth:`flush`)."""
        self._t.append(f.t)
        self._pos.append(f.xpos.copy())
        self._quat.append(f.xquat.copy())
        sig = self._sig
        q = f.q

        t = f.t

        def put(key: str, value: float) -> None:
            times, values = sig.setdefault(key, ([], []))
            times.append(t)
            values.append(float(value))

        if self.has_platform:
            for i, k in enumerate(("x", "y", "theta")):
                put(f"signals/platform/{k}", q[i])
        if self.has_arm:
            for i, k in enumerate(("theta1", "theta2", "theta3", "phi")):
                put(f"signals/joints/{k}", q[3 + i])
        self._zeta.append(f.zeta)
        self._zeta_ref.append(f.zeta_ref)
        for k in ERROR_SIGNALS:  # log10: 1e-3 beside 6e-7 reads as -3 beside -6.2
            if k in f.errors:
                put(f"signals/log10_errors/{k}", math.log10(max(abs(f.errors[k]), LOG_FLOOR)))
        for k, v in f.slip.items():
            put(f"signals/slip/{k}", v)
        if "lambda" in f.governor:
            put("signals/governor/lambda", f.governor["lambda"])
        for k, v in f.torque.items():
            put(f"signals/torque/{k.replace('/', '.')}", v)
        if self.has_platform:
            self._trail.append([float(q[0]), float(q[1]), 0.01])
            if len(self._trail) > TRAIL_POINTS:
                self._trail = self._trail[::2]
            self._target = f.platform_target
        if (
            self._t[-1] - self._t[0] >= self.flush_s
            or time.monotonic() - self._flushed_at >= FLUSH_WALL_S
        ):
            self.flush()

    def flush(self) -> None:
        """Send the buffered frames to the recording as columns."""
        self._flushed_at = time.monotonic()
        if not self._t:
            return
        rr = self.rr
        times = rr.TimeColumn("sim_time", duration=np.asarray(self._t))
        pos = np.asarray(self._pos)
        quat = np.asarray(self._quat)[:, :, [1, 2, 3, 0]]  # wxyz -> xyzw
        for i, body in enumerate(self.scene.bodies):
            self.rec.send_columns(
                entity_of(body),
                indexes=[times],
                columns=rr.Transform3D.columns(translation=pos[:, i], quaternion=quat[:, i]),
            )
        for key, rows in (
            ("signals/zeta/actual", self._zeta),
            ("signals/zeta/reference", self._zeta_ref),
        ):
            self.rec.send_columns(
                key,
                indexes=[times],
                columns=rr.Scalars.columns(scalars=np.ravel(rows)).partition(
                    [len(ZETA_NAMES)] * len(rows)
                ),
            )
        for key, (ts, values) in self._sig.items():
            self.rec.send_columns(
                key,
                indexes=[rr.TimeColumn("sim_time", duration=np.asarray(ts))],
                columns=rr.Scalars.columns(scalars=np.asarray(values)),
            )
        if self._trail:  # the path so far, and the target, at the last buffered time
            self.rec.set_time("sim_time", duration=self._t[-1])
            self.rec.log(
                "world/path", rr.LineStrips3D([self._trail], colors=[(30, 90, 200)], radii=[0.008])
            )
            if self._target is not None:
                x, y, _ = self._target
                self.rec.log(
                    "world/target",
                    rr.Points3D([[x, y, 0.02]], colors=[(220, 30, 30)], radii=[0.05]),
                )
        self._t, self._pos, self._quat = [], [], []
        self._sig = {}
        self._zeta, self._zeta_ref = [], []

    def close(self) -> None:
        """Flush what is buffered and close the recording."""
        try:
            self.flush()
        finally:
            self.rec.flush()
            self.rec.disconnect()
            restore_pandas_check()


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on now."""
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def entity_of(body: str) -> str:
    """Entity path of a body; '/' in MJCF names (``ncs_arm/link1``) would nest entities."""
    return "world/" + body.replace("/", ".")


def _quat_to_mat(wxyz: Any) -> np.ndarray:
    import mujoco

    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(wxyz, dtype=float))
    return R.reshape(3, 3)
