"""Two processes over DDS on loopback: the simulator node and the attendant node close the loop.

In lockstep the outcome equals the in-process loop with the same stack; both
recordings read back with every message.
"""

import errno
import io
import json
import math
import os
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from dds_domain import free_domain
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from attendant.io.recording import McapRecorder, read_recording
from attendant.io.ros2.attendant_node import AttendantNode, AttendantNodeConfig
from attendant.io.ros2.node import NodeConfig
from attendant.io.ros2.stack import StackOutput
from attendant.sim import SimEnv
from attendant.types import HumanState, Pose2D, Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config" / "cyclonedds-loopback.xml"
DURATION_S = 2.0


class OdometryPStack:
    """Drives the odometry pose toward (2.0, 2.5) with a P law; vx also depends on the scan count."""

    def step(self, scans, odometry, stamp_s):
        p = odometry.pose
        ex, ey = 2.0 - p.x_m, 2.5 - p.y_m
        c, s = math.cos(p.yaw_rad), math.sin(p.yaw_rad)
        cmd = Twist2D(0.8 * (c * ex + s * ey) * len(scans) / 4, 0.8 * (-s * ex + c * ey), 0.3)
        return StackOutput(cmd, (), HumanState.WALKING, Pose2D(2.0, 2.5, 0.0))


class _FullAfter(io.BytesIO):
    def __init__(self, capacity: int) -> None:
        super().__init__()
        self.capacity = capacity
        self.saved = b""

    def flush(self) -> None:
        if len(self.getvalue()) > self.capacity:
            raise OSError(errno.ENOSPC, "No space left on device")
        self.saved = self.getvalue()


def test_two_process_loop_matches_in_process_and_records(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    domain = free_domain()
    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri()}
    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())
    sim_rec = tmp_path / "sim"
    sim_cmd = [sys.executable, "-m", "attendant.cli", "ros2", "sim", "scenario1", "--seed", "4"]
    sim_cmd += ["--lockstep", "--cmd-timeout", "3", "--duration", str(DURATION_S), "--domain-id", str(domain), "--json"]
    sim_cmd += ["--wait-for-subscribers", "20", "--record", str(sim_rec), "--remap", "odom:=robot/odom"]
    child = subprocess.Popen(sim_cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    scenario = load_scenario(resolve_scenario("scenario1"))
    full = _FullAfter(200_000)  # the attendant's recording "disk" fills up mid-run
    recorder = McapRecorder(full)
    node = AttendantNode(
        NodeConfig("attendant", domain, remaps=(("odom", "robot/odom"),)),
        lambda grid, seats, cfg: OdometryPStack(),
        seats=scenario.seats,
        config=AttendantNodeConfig(frame_window_s=0.5),  # lockstep on a loaded host: wait for every scan
        recorder=recorder,
    )
    try:
        deadline = time.monotonic() + 50
        while child.poll() is None and time.monotonic() < deadline:
            node.spin(0.05)
        out, err = child.communicate(timeout=10)
    finally:
        if child.poll() is None:
            child.kill()
        node.close()
        recorder.close()
    assert child.returncode == 0, err
    summary = json.loads(out)
    steps = round(DURATION_S * 40)
    assert summary["steps"] == steps and summary["stale_command_steps"] == summary["late_commands_dropped"] == 0
    assert summary["frames_answered"] == steps and node.summary.frames == steps
    assert node.summary.partial_frames == 0
    assert not recorder.recording and recorder.error is not None  # the recording stopped, the robot did not

    # The same stack in-process gives the same final pose.
    sim = SimEnv(scenario)
    obs = sim.reset(4)
    stack = OdometryPStack()
    for _ in range(steps):
        obs, truth = sim.step(stack.step(obs.scans, obs.odometry, obs.stamp_s).cmd)
    assert summary["final_robot_pose"] == pytest.approx(
        [truth.robot.x_m, truth.robot.y_m, truth.robot.yaw_rad], abs=6e-4
    )
    assert truth.robot.distance_to(scenario.robot_start) > 0.3

    # The simulator's recording holds every message it sent and received.
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(sim_rec) as reader:
        counts = Counter(c.topic for c, _, _ in reader.messages())
        for c, _, data in reader.messages():
            store.deserialize_cdr(data, c.msgtype)
    for topic in ("/scan/front_shin", "/scan/rear_shin", "/scan/front_waist", "/scan/rear_waist"):
        assert counts[topic] == steps
    assert counts["/robot/odom"] == counts["/tf"] == counts["/ground_truth/people"] == steps
    assert counts["/map"] == counts["/tf_static"] == 1
    assert counts["/cmd_vel"] == summary["commands_received"] >= steps
    assert len(list(read_recording(sim_rec))) == sum(counts.values())
    partial = tmp_path / "attendant.mcap"
    partial.write_bytes(full.saved)
    assert (sim_rec / "metadata.yaml").exists()
    assert len(list(read_recording(partial))) > 10
