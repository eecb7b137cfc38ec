"""The default Rerun layout of a run: the robot beside the paper's plots."""

from __future__ import annotations

from typing import Any

CHASSIS_ENTITY = "world/chassis"
"""The entity of the platform's chassis body, which carries its transform
(:func:`nhmm.recording.rerun_writer.entity_of`)."""


ZETA_COLORS = {
    "v": (31, 119, 180),
    "omega": (255, 127, 14),
    "eta1": (44, 160, 44),
    "eta2": (214, 39, 40),
}
"""One colour per auxiliary velocity: actual drawn full and wide, reference pale and thin."""

SLIP_PANELS = {
    "slip [m/s], constraint residual ‖J q̇‖ [m/s, rad/s]": (
        "platform_lateral_mps",
        "platform_longitudinal_mps",
        "gear_tangential_mps",
        "constraint_residual",
    ),
    "friction use [-] (1: slides), train deflection [rad]": (
        "wheel_friction_use",
        "gear_friction_use",
        "train_deflection_rad",
    ),
}
"""The slip meter's signals (:mod:`nhmm.plants.mujoco.slip`), a panel per kind of unit."""

COLOR_NAMES = dict(zip(ZETA_COLORS.values(), ("blue", "orange", "green", "red"), strict=True))


def zeta_title() -> str:
    """The ζ plot's title, naming its 8 series by colour: a legend of 8 rows would cover
    a third of the plot, so it has none.
    """
    names = {"v": "v [m/s]", "omega": "ω", "eta1": "η1", "eta2": "η2"}
    series = ", ".join(f"{names[k]} {COLOR_NAMES[c]}" for k, c in ZETA_COLORS.items())
    return f"ζ: {series} [rad/s]; wide: actual, pale: reference ζr"


def blueprint(
    has_platform: bool,
    has_arm: bool,
    start: Any = (0.0, 0.0),
    governed: bool = False,
    *,
    playback_speed: float | None = None,
) -> Any:
    """The default layout: the robot (camera on it, following the chassis) beside the
    paper's plots, ζ actual vs reference, errors, torques and slip (and λ when governed).

    Args:
        has_platform: The model has the platform (its plots).
        has_arm: The model has the arm (its plots).
        start: The platform's start (x, y) [m]: where the camera looks first.
        governed: The run has a governor (a plot of its λ).
        playback_speed: The time panel's speed (e.g. 1000: a recording plays to its end
            at once, what a screenshot of the run's last instant needs; docs/viewer.md).
    """
    import rerun.blueprint as rrb

    def plot(origin: str, name: str, corner: str = "LeftBottom", **kw: Any) -> Any:
        # the legend in a corner, over the plot's first seconds (the signals' start),
        # where it covers least of a run that settles; none ("") where the title names
        # the series: every other plot has at most 4 (SLIP_PANELS)
        legend = rrb.PlotLegend(
            corner=getattr(rrb.Corner2D, corner or "LeftBottom"), visible=bool(corner)
        )
        return rrb.TimeSeriesView(origin=origin, name=name, plot_legend=legend, **kw)

    pairs = []  # plots side by side, two a row
    if has_arm:
        pairs.append(plot("signals/joints", "joint angles [rad] (Figs 4-5)"))
    if has_platform:
        pairs.append(plot("signals/platform", "platform x, y [m], θ [rad] (Figs 6-7)"))
    pairs.append(plot("signals/log10_errors", "log10 of the errors to target [log10 m, rad]"))
    pairs.append(plot("signals/torque", "motor torque [N m]"))
    for name, keys in SLIP_PANELS.items():
        pairs.append(plot("signals/slip", name, contents=[f"+ /signals/slip/{k}" for k in keys]))
    if governed:
        pairs.append(plot("signals/governor", "governor λ [-]"))
    rows = [rrb.Horizontal(*pairs[i : i + 2]) for i in range(0, len(pairs), 2)]
    # ζ in a row of its own: its 8 series are named in its title, which needs the width
    rows.insert(1, plot("signals/zeta", zeta_title(), corner=""))
    if has_platform:
        # a chase camera: the view's space is the chassis' own frame (the entity that
        # carries its transform), so the eye, fixed in that frame behind and left of the
        # robot, goes where the chassis goes. (rerun 0.46's EyeControls3D tracking_entity
        # with a given eye position kept the eye where it started: measured, docs/viewer.md)
        robot = rrb.Spatial3DView(
            origin=CHASSIS_ENTITY,
            contents=["/world/**"],
            name="robot (camera on the chassis)",
            eye_controls=rrb.EyeControls3D(
                position=(-1.6, -1.9, 1.2), look_target=(0.0, 0.0, 0.2), eye_up=(0.0, 0.0, 1.0)
            ),
        )
    else:  # the arm alone stands still: a fixed eye on it
        x0, y0 = float(start[0]), float(start[1])
        eye = rrb.EyeControls3D(
            position=(x0 - 1.1, y0 - 1.3, 0.9), look_target=(x0, y0, 0.25), eye_up=(0.0, 0.0, 1.0)
        )
        robot = rrb.Spatial3DView(origin="world", name="robot", eye_controls=eye)
    time = (
        []
        if playback_speed is None
        else [rrb.TimePanel(timeline="sim_time", playback_speed=playback_speed, state="collapsed")]
    )
    return rrb.Blueprint(
        rrb.Horizontal(robot, rrb.Vertical(*rows), column_shares=[2, 3]),
        *time,
        collapse_panels=True,
    )
