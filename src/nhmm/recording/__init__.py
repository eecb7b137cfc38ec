"""Recordings of runs: MCAP (Foxglove) and Rerun ``.rrd``, written while the run goes.

Both writers stream as the run advances and finalize in ``finally``, so a
recording on disk reads back after an exception, Ctrl-C (the run stops and
the files are closed) or a kill (MCAP: every completed chunk decodes; Rerun:
every flushed batch).
"""

from nhmm.recording.frames import Frame, SceneGeometry, scene_geometry

__all__ = ["Frame", "SceneGeometry", "scene_geometry"]
