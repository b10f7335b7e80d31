"""`attendant ros2 sim --record` killed by SIGKILL mid-run: `attendant ros2 recover` completes its recording."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from dds_domain import free_domain
from rosbags.rosbag2 import Reader

from attendant.io.recording import read_recording

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


def test_a_simulator_killed_mid_recording_is_recovered_whole(tmp_path: Path) -> None:
    rec, fixed = tmp_path / "k1", tmp_path / "k1fixed"
    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri()}
    cmd = [
        sys.executable,
        "-m",
        "attendant.cli",
        "ros2",
        "sim",
        "scenario1",
        "--rate-factor",
        "2",
        "--wait-for-attendant",
        "0",
    ]
    cmd += ["--domain-id", str(free_domain()), "--record", str(rec)]
    sim = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    mcap = rec / "k1_0.mcap"
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and sim.poll() is None:
            if mcap.exists() and mcap.stat().st_size > 300_000:  # about 1.5 s of simulated time
                break
            time.sleep(0.05)
        assert sim.poll() is None, sim.communicate()[1]
    finally:
        sim.send_signal(signal.SIGKILL)
        _, err = sim.communicate(timeout=10)
    assert sim.returncode == -signal.SIGKILL, err
    readable = [(m.topic, m.log_time_ns, m.data) for m in read_recording(rec)]
    done = subprocess.run(
        [sys.executable, "-m", "attendant.cli", "ros2", "recover", str(rec), str(fixed)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout == f"{fixed}: {len(readable)} messages recovered from {rec}\n"
    with Reader(fixed) as reader:
        assert reader.message_count == len(readable) > 100
        assert [(c.topic, t, bytes(d)) for c, t, d in reader.messages()] == readable
        topics = {c.topic for c in reader.connections}
    assert {"/map", "/tf_static", "/odom", "/tf", "/ground_truth/robot"} <= topics
    assert any(t.startswith("/scan/") for t in topics)
    # The recording itself is left as the kill left it.
    assert [(m.topic, m.log_time_ns, m.data) for m in read_recording(rec)] == readable
