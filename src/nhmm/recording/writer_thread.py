"""Recorders fed on a thread of their own: the run hands over a frame and goes on.

Encoding a frame (MCAP's protobuf and JSON, Rerun's columns) costs about as much as ten
compiled control steps; on a thread it overlaps the simulation, whose compiled steps do
not hold the GIL. The queue is short (:data:`QUEUE`), so a run that outpaces its
recorders waits for them rather than piling frames up: what a kill -9 can lose is the
queue plus what each writer itself had not flushed. An error in a recorder is raised in
the run at its next frame or at close.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence
from typing import Protocol, TypeAlias

from nhmm.recording.frames import Frame

QUEUE = 2
"""Frames, or stretches of a run's logged rows, that may wait for the recorders."""


class Recorder(Protocol):
    """What the writer thread hands frames to (an MCAP or Rerun writer, a viewer)."""

    def write(self, frame: Frame) -> None:
        """Record one frame."""
        ...

    def close(self) -> None:
        """Finish and close the recording."""
        ...


Job: TypeAlias = Frame | Callable[[], list[Frame]]
"""A frame, or a function that makes frames on the thread (from a stretch's logged rows)."""


class WriterThread:
    """Writes frames to ``recorders`` on a daemon thread, in order."""

    def __init__(self, recorders: Sequence[Recorder]) -> None:
        self.recorders = list(recorders)
        self._q: queue.Queue[Job | None] = queue.Queue(maxsize=QUEUE)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="nhmm-recorders", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while (job := self._q.get()) is not None:
            if self._error is not None:
                continue  # drain: the run learns of the error at its next put
            try:
                for frame in [job] if isinstance(job, Frame) else job():
                    for r in self.recorders:
                        r.write(frame)
            except BaseException as err:
                self._error = err

    def write(self, job: Job) -> None:
        """Queue a frame, or a function that makes frames here (waits while the queue is
        full).
        """
        self._raise()
        self._q.put(job)

    def _raise(self) -> None:
        if self._error is not None:
            err, self._error = self._error, None
            raise err

    def close(self) -> None:
        """Write what is queued, stop the thread, close the recorders (all of them)."""
        self._q.put(None)
        self._thread.join()
        errors: list[BaseException] = [] if self._error is None else [self._error]
        for r in self.recorders:
            try:
                r.close()
            except BaseException as err:
                errors.append(err)
        self._error = None
        if errors:
            raise errors[0]
