"""What a recorder gets: the robot's geometry once, then one :class:`Frame` per record step."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np


@dataclass(frozen=True)
class GeomShape:
    """One MJCF geom in its body's frame (MuJoCo conventions: size = half sizes / radii)."""

    name: str
    kind: str  # "box" | "sphere" | "ellipsoid" | "capsule" | "cylinder" | "plane"
    size: tuple[float, float, float]
    pos: tuple[float, float, float]
    quat_wxyz: tuple[float, float, float, float]
    rgba: tuple[float, float, float, float]

    @property
    def half_sizes(self) -> tuple[float, float, float]:
        """Half extents along the geom's axes (box, sphere, ellipsoid; plane: 10 m × 10 m × 0)."""
        sx, sy, sz = self.size
        if self.kind == "sphere":
            return sx, sx, sx
        if self.kind == "plane":
            return 10.0, 10.0, 0.0005
        return sx, sy, sz


@dataclass(frozen=True)
class SceneGeometry:
    """Bodies (by name, world excluded) and their geoms."""

    bodies: tuple[str, ...]
    geoms: dict[str, tuple[GeomShape, ...]]


_KINDS = {
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
}


def body_name(m: mujoco.MjModel, b: int) -> str:
    """Body ``b``'s name in model ``m`` (``body<b>`` if it has none)."""
    return m.body(b).name or f"body{b}"


def scene_geometry(m: mujoco.MjModel, *, max_group: int = 3) -> SceneGeometry:
    """Geometry for the viewers: every primitive geom of group <= max_group, per body.

    Collision geoms (group 3) that duplicate a visual one (same body, same kind of
    place) are kept: the viewers colour them alike, and the arm's gears are
    collision-only geoms.
    """
    bodies = tuple(range(1, m.nbody))
    geoms: dict[str, list[GeomShape]] = {body_name(m, b): [] for b in (0, *bodies)}
    for g in range(m.ngeom):
        kind = _KINDS.get(int(m.geom_type[g]))
        if kind is None or m.geom_group[g] > max_group:
            continue
        b = int(m.geom_bodyid[g])
        rgba = tuple(float(v) for v in m.geom_rgba[g])
        if kind == "plane":
            rgba = (0.35, 0.4, 0.45, 1.0)
        geoms[body_name(m, b)].append(
            GeomShape(
                name=m.geom(g).name or f"geom{g}",
                kind=kind,
                size=tuple(float(v) for v in m.geom_size[g]),  # type: ignore[arg-type]
                pos=tuple(float(v) for v in m.geom_pos[g]),  # type: ignore[arg-type]
                quat_wxyz=tuple(float(v) for v in m.geom_quat[g]),  # type: ignore[arg-type]
                rgba=rgba,  # type: ignore[arg-type]
            )
        )
    return SceneGeometry(
        bodies=tuple(body_name(m, b) for b in bodies),
        geoms={k: tuple(v) for k, v in geoms.items()},
    )


@dataclass
class Frame:
    """The state of a run at one record instant (SI units)."""

    t: float
    q: np.ndarray
    zeta: np.ndarray
    zeta_ref: np.ndarray
    zeta_ref_dot: np.ndarray
    xpos: np.ndarray
    """Body positions, shape (nbody - 1, 3), order of :attr:`SceneGeometry.bodies`."""
    xquat: np.ndarray
    """Body orientations (w, x, y, z), shape (nbody - 1, 4)."""
    torque: dict[str, float] = field(default_factory=dict)
    errors: dict[str, float] = field(default_factory=dict)
    slip: dict[str, float] = field(default_factory=dict)
    governor: dict[str, float] = field(default_factory=dict)
    """λ, λ̇ and the law's clock s of a governed run; {} otherwise."""
    platform_target: tuple[float, ...] | None = None
    """The platform's target pose (x, y, θ) at t (None without a platform)."""
