"""``nhmm run --view mujoco``: MuJoCo's own passive viewer, following the run.

The viewer shows the plant's MuJoCo data as it steps (the mujoco plant), or a
model posed at each recorded configuration (kinematic and ideal plants). It
needs a display; without one the run is refused before it starts.
"""

from __future__ import annotations

import os
from typing import Any

from nhmm.errors import NhmmError
from nhmm.plants.base import Plant
from nhmm.recording.frames import Frame


class MujocoView:
    """A recorder that syncs ``mujoco.viewer.launch_passive`` at each recorded frame.

    Args:
        plant: The running plant.
        poser: A model to pose at each frame's q when the plant has no MuJoCo state of
            its own (None: the plant's).
    """

    def __init__(self, plant: Plant, poser: Any) -> None:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise NhmmError(
                "--view mujoco opens a window and needs a display (DISPLAY is not set); "
                "use --view rerun with --connect URL, or record and open run.rrd later"
            )
        import mujoco.viewer

        self.plant, self.poser = plant, poser
        model, data = self._state(None)
        try:
            self.handle = mujoco.viewer.launch_passive(model, data)
        except Exception as err:  # no GL context, no window system
            raise NhmmError(f"--view mujoco: MuJoCo's viewer could not open: {err}") from None

    def _state(self, q: Any) -> tuple[Any, Any]:
        state = self.plant.mj_state() if self.poser is None else None
        if state is not None:
            return state
        if q is not None:
            self.poser.pose(q)
        return self.poser.model, self.poser.data

    def write(self, frame: Frame) -> None:
        """Show one frame in the viewer (skipped once its window is closed)."""
        if not self.handle.is_running():
            return  # the user closed the window: the run goes on
        with self.handle.lock():
            self._state(frame.q)
        self.handle.sync()

    def close(self) -> None:
        """Close the viewer."""
        self.handle.close()
