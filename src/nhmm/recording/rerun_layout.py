"""The default Rerun layout of a run: the robot beside the paper's plots."""

from __future__ import annotations

from typing import Any


def blueprint(
    has_platform: bool, has_arm: bool, start: Any = (0.0, 0.0), governed: bool = False
) -> Any:
    """The default layout: the robot (camera on it, following the chassis) beside the
    paper's plots, ζ actual vs reference, errors, torques and slip (and λ when governed).

    Args:
        start: The platform's start (x, y) [m]: where the camera looks first.
        governed: The run has a governor (a plot of its λ).
    """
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
    plots.append(
        rrb.TimeSeriesView(origin="signals/zeta", name="ζ actual (wide) vs ζr reference (pale)")
    )
    plots.append(rrb.TimeSeriesView(origin="signals/errors", name="errors to target"))
    plots.append(rrb.TimeSeriesView(origin="signals/torque", name="motor torque [N m]"))
    plots.append(rrb.TimeSeriesView(origin="signals/slip", name="slip, friction use"))
    if governed:
        plots.append(rrb.TimeSeriesView(origin="signals/governor", name="governor λ"))
    x0, y0 = float(start[0]), float(start[1])
    eye = rrb.EyeControls3D(
        position=(x0 - 1.1, y0 - 1.3, 0.9),
        look_target=(x0, y0, 0.25),
        eye_up=(0.0, 0.0, 1.0),
        tracking_entity="world/chassis" if has_platform else None,
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="robot", eye_controls=eye),
            rrb.Grid(*plots),
            column_shares=[1, 1],
        ),
        collapse_panels=True,
    )
