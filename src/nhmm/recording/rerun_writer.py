"""Rerun recording (``.rrd``): robot geometry, body poses on ``sim_time``, signals.

Geometry is logged once as static primitives under ``world/<body>/...`` in
each body's frame; body poses are ``Transform3D`` columns on the
``sim_time`` timeline; signals (ζ vs ζr, joints, errors, slip) are scalar
columns under ``signals/``. Everything time-varying is buffered and sent
with ``send_columns`` every ``flush_s`` of simulated time (0.5 s), so
recording costs a few array appends per frame and a killed run loses at most
that much (``nhmm recover`` makes the cut file complete again); the buffer is
flushed and the file closed in ``close()`` (called from ``finally``). Each
signal keeps its own times: a signal that starts later than the others (slip,
from the first physics step on) is sent from its first value.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from nhmm.recording.frames import Frame, SceneGeometry
from nhmm.state import ZETA_NAMES


def _rgba(rgba: tuple[float, ...]) -> list[int]:
    return [round(255 * c) for c in rgba]


def _xyzw(wxyz: Any) -> list[float]:
    w, x, y, z = (float(v) for v in wxyz)
    return [x, y, z, w]


def blueprint(has_platform: bool, has_arm: bool) -> Any:
    """The default layout: the robot beside the paper's plots."""
    import rerun.blueprint as rrb

    plots = []
    if has_arm:
        plots.append(
            rrb.TimeSeriesView(origin="signals/joints", name="joint angles [rad] (Figs 4-5)")
        )
    if has_platform:
        plots.append(
            rrb.TimeSeriesView(origin="signals/platform", name="platform x, y, θ (Figs 6-7)")
        )
    plots.append(rrb.TimeSeriesView(origin="signals/zeta", name="ζ (actual) vs ζr (reference)"))
    plots.append(rrb.TimeSeriesView(origin="signals/errors", name="errors"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="robot"),
            rrb.Vertical(*plots),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


class RerunRecorder:
    """Writes one ``.rrd`` per run."""

    def __init__(
        self,
        path: Path,
        scene: SceneGeometry,
        *,
        name: str,
        properties: dict[str, str],
        has_platform: bool,
        has_arm: bool,
        flush_s: float = 0.5,
    ) -> None:
        os.environ.setdefault("RERUN_TELEMETRY_ENABLED", "false")
        import rerun as rr

        self.rr = rr
        self.path = path
        self.scene = scene
        self.has_platform, self.has_arm = has_platform, has_arm
        self.flush_s = flush_s
        self.rec = rr.RecordingStream("nhmm", recording_id=name)
        self.rec.save(str(path), default_blueprint=blueprint(has_platform, has_arm))
        self.rec.send_recording_name(name)
        for k, v in properties.items():
            self.rec.send_property(k, rr.AnyValues(value=v))
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._log_geometry()
        self._t: list[float] = []
        self._pos: list[np.ndarray] = []
        self._quat: list[np.ndarray] = []
        self._sig: dict[str, tuple[list[float], list[float]]] = {}
        """Per signal entity: (times [s], values) since the last flush."""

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
        for i, k in enumerate(ZETA_NAMES):
            put(f"signals/zeta/{k}/actual", f.zeta[i])
            put(f"signals/zeta/{k}/reference", f.zeta_ref[i])
        for k, v in f.errors.items():
            put(f"signals/errors/{k}", v)
        for k, v in f.slip.items():
            put(f"signals/slip/{k}", v)
        for k, v in f.torque.items():
            put(f"signals/torque/{k}", v)
        if self._t[-1] - self._t[0] >= self.flush_s:
            self.flush()

    def flush(self) -> None:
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
        for key, (ts, values) in self._sig.items():
            self.rec.send_columns(
                key,
                indexes=[rr.TimeColumn("sim_time", duration=np.asarray(ts))],
                columns=rr.Scalars.columns(scalars=np.asarray(values)),
            )
        self._t, self._pos, self._quat = [], [], []
        self._sig = {}

    def close(self) -> None:
        try:
            self.flush()
        finally:
            self.rec.flush()
            self.rec.disconnect()


def entity_of(body: str) -> str:
    """Entity path of a body; '/' in MJCF names (``ncs_arm/link1``) would nest entities."""
    return "world/" + body.replace("/", ".")


def _quat_to_mat(wxyz: Any) -> np.ndarray:
    import mujoco

    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(wxyz, dtype=float))
    return R.reshape(3, 3)
