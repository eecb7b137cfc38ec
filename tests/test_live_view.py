"""`nhmm run --view`: the run streams to a Rerun gRPC server as it goes.

The test starts a headless Rerun server (`rerun --port P --save FILE`: it listens for
SDKs on 127.0.0.1:P and writes what arrives) and checks what it received.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from nhmm.cli import main
from nhmm.recording.inspect import inspect_rrd
from nhmm.recording.rerun_writer import free_port

RERUN = Path(sys.executable).with_name("rerun")


def _wait_listening(proc: subprocess.Popen, log: Path, timeout: float = 30) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if "Listening for gRPC connections" in log.read_text(errors="replace"):
            return
        assert proc.poll() is None, log.read_text()
        time.sleep(0.1)
    raise AssertionError("the Rerun server did not start: " + log.read_text())


def test_view_streams_the_run_to_a_rerun_server(tmp_path, capsys):
    port = free_port()
    received = tmp_path / "received.rrd"
    log = tmp_path / "server.log"
    env = dict(os.environ, RERUN_TELEMETRY_ENABLED="false")
    with log.open("w") as fh:
        server = subprocess.Popen(
            [str(RERUN), "--port", str(port), "--save", str(received)],
            stdout=fh,
            stderr=subprocess.STDOUT,
            env=env,
        )
    try:
        _wait_listening(server, log)
        url = f"rerun+http://127.0.0.1:{port}/proxy"
        out = tmp_path / "run"
        args = ["run", "paper_7_1_arm_ncs", "--duration", "3.0", "--out", str(out)]
        assert main([*args, "--no-record", "--view", "--connect", url]) == 0
        time.sleep(1.0)  # let the server write what it got
    finally:
        server.send_signal(signal.SIGINT)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
    assert not (out / "run.rrd").exists()  # --no-record: streamed only
    info = inspect_rrd(received)
    assert info["recordings"] == ["paper_7_1_arm_ncs_kinematic"]
    assert info["scenario"] == "paper_7_1_arm_ncs"
    frames = 301  # 3 s at the 100 Hz record rate, t = 0 included
    assert info["entities"]["/signals/joints/theta1"] == frames
    assert info["entities"]["/world/chassis"] == frames
    # the platform's trail, per flush: every 2 s simulated (rerun_writer), and at the end
    assert info["entities"]["/world/path"] >= 2
    assert info["time_span_s"][1] == 3.0


def test_view_mujoco_without_a_display_is_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "m"
    args = ["run", "paper_7_1_arm_ncs", "--plant", "mujoco", "--duration", "0.05"]
    assert main([*args, "--out", str(out), "--view", "mujoco"]) == 2
    assert "needs a display" in capsys.readouterr().err


def test_connect_needs_view(tmp_path, capsys):
    args = ["run", "paper_7_1_arm_ncs", "--duration", "0.05", "--out", str(tmp_path / "c")]
    assert main([*args, "--connect", "rerun+http://127.0.0.1:1/proxy"]) == 2
    assert "--connect URL goes with --view" in capsys.readouterr().err
