"""The Rerun viewer that ``--view`` starts: its own process group, stopped with all it
started when the run's process exits or the user presses Ctrl-C.

rerun-sdk's ``spawn`` starts a detached viewer whose PID it does not return, through the
``rerun`` Python script, which starts the native binary as its child: killing the script
left the native viewer running. Here the native binary is started directly, as the leader
of a new session, and the whole group is signalled.
"""

from __future__ import annotations

import atexit
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

SPAWNED: list[subprocess.Popen[bytes]] = []
"""Viewers this process started (``--view``): each the leader of its own process group."""


def viewer_command(port: int) -> list[str]:
    """The native Rerun viewer listening on ``port`` (the binary rerun-sdk ships, not the
    ``rerun`` Python script, which would start it as a child of its own).
    """
    import rerun_cli

    native = Path(rerun_cli.__file__).with_name("rerun")
    exe = [str(native)] if native.is_file() else [sys.executable, "-m", "rerun_cli"]
    return [*exe, "--port", str(port), "--memory-limit", "75%", "--server-memory-limit", "1GiB"]


def spawn_viewer(port: int) -> subprocess.Popen[bytes]:
    """Start a Rerun viewer on ``port`` in a process group of its own, stopped (with
    everything it started) when this process exits (:func:`stop_viewers`).
    """
    proc = subprocess.Popen(
        viewer_command(port),
        start_new_session=True,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    if not SPAWNED:
        atexit.register(stop_viewers)
    SPAWNED.append(proc)
    _wait_for_port(port, proc)
    return proc


def _wait_for_port(port: int, proc: subprocess.Popen[bytes], timeout_s: float = 10.0) -> None:
    """Until the viewer accepts connections (or it exited, or ``timeout_s`` passed)."""
    import socket

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        with socket.socket() as sock:
            if sock.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.05)


def stop_process_group(proc: subprocess.Popen[bytes], timeout_s: float = 2.0) -> None:
    """SIGTERM to ``proc``'s process group (it and its children), SIGKILL after
    ``timeout_s``; reaps ``proc``.
    """
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=timeout_s)
            if sig == signal.SIGTERM:  # the leader is gone; make sure its children are too
                os.killpg(proc.pid, signal.SIGKILL)
            break
        except subprocess.TimeoutExpired:
            continue
        except ProcessLookupError:
            break
    proc.poll()


def stop_viewers() -> None:
    """Stop every viewer :func:`spawn_viewer` started."""
    while SPAWNED:
        stop_process_group(SPAWNED.pop())


def wait_for_viewers() -> None:
    """Block until the user closes the spawned viewers (Ctrl-C: stop them now)."""
    try:
        for proc in SPAWNED:
            proc.wait()
    except KeyboardInterrupt:
        pass
    finally:
        stop_viewers()
