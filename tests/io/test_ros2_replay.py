"""Replaying bags through a stack: frames grouped across scanners, mounts from tf_static, outputs recorded."""

import os
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from attendant.errors import AttendantError
from attendant.io.recording import McapRecorder
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.replay import ReplayConfig, replay_bag
from attendant.io.ros2.stack import StackOutput
from attendant.types import HumanState, LaserScan, Odometry, Pose2D, Twist2D

DATA = Path(os.environ.get("ATTENDANT_DATA", Path(__file__).resolve().parents[2].parent / "shared" / "data"))


class CountingStack:
    def __init__(self) -> None:
        self.frames: list[tuple[tuple[str, ...], float, float]] = []

    def step(self, scans, odometry, stamp_s):
        assert all(s.mount is not None for s in scans)
        self.frames.append((tuple(s.frame_id for s in scans), odometry.pose.x_m, stamp_s))
        return StackOutput(Twist2D(0.1, 0.0, 0.0), (), HumanState.SITTING, Pose2D(1.0, 2.0, 0.0))


def _bag(path: Path, frames: int) -> None:
    fam = cv.rosbags_family()
    with McapRecorder.open(path) as rec:
        mounts = [
            cv.FrameTransform(0.0, "base_link", "front", Pose2D(0.25, 0.0, 0.0), 0.3),
            cv.FrameTransform(0.0, "base_link", "rear", Pose2D(-0.25, 0.0, np.pi), 0.3),
        ]
        rec.write("tf_static", cv.tf_message_to_ros(mounts, fam), 0, QosProfile.LATCHED)
        for k in range(frames):
            t = 100.0 + 0.025 * k
            ns = round(t * 1e9)
            rec.write("odom", cv.odometry_to_ros(Odometry(t - 0.001, Pose2D(0.01 * k, 0.0, 0.0)), fam), ns - 1_000_000)
            for j, name in enumerate(("front", "rear")):
                scan = LaserScan(t + 0.002 * j, name, -2.0, 0.01, 0.1, 20.0, np.full(401, 3.0))
                rec.write(f"scan/{name}", cv.laser_scan_to_ros(scan, fam), ns + 2_000_000 * j)


def test_replay_groups_frames_and_records_outputs(tmp_path: Path) -> None:
    bag = tmp_path / "in"  # a rosbag2 folder
    _bag(bag, 30)
    stack = CountingStack()
    out = tmp_path / "out"
    config = ReplayConfig(scan_topics=("/scan/front", "/scan/rear"), odom_topic="/odom")
    with McapRecorder.open(out) as rec:
        summary = replay_bag(bag, stack, config, rec)
    assert summary.frames == 30 and summary.scans == 60
    assert all(f[0] == ("front", "rear") for f in stack.frames)
    assert [round(f[1], 6) for f in stack.frames] == [round(0.01 * k, 6) for k in range(30)]
    with Reader(out) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts == {
        "/scan/front": 30,
        "/scan/rear": 30,
        "/odom": 30,
        "/cmd_vel": 30,
        "/people": 30,
        "/target/state": 30,
        "/goal": 30,
    }
    with pytest.raises(AttendantError, match="no mount"):
        replay_bag(bag, stack, ReplayConfig(scan_topics=("/scan/front",), base_frame="chassis"))


def test_replay_of_a_ros1_bag_with_three_scanners() -> None:
    bag = DATA / "leg_tracker" / "negative_2.bag"
    if not bag.exists():
        pytest.skip(f"real data not found at {bag} (set ATTENDANT_DATA)")
    stack = CountingStack()
    mount = (Pose2D(0.0, 0.0, 0.0), 0.3)
    config = ReplayConfig(
        scan_topics=("/left_scan", "/rear_scan", "/right_scan"),
        odom_topic=None,
        mounts={"left_laser": mount, "rear_laser": mount, "right_laser": mount},
        frame_window_s=0.12,
    )
    summary = replay_bag(bag, stack, config)
    assert summary.scans == 435 + 435 + 434
    assert summary.frames == 435
    assert sum(len(f[0]) == 3 for f in stack.frames) == 434
    stamps = [f[2] for f in stack.frames]
    assert stamps == sorted(stamps)


def test_replay_and_recover_commands(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from attendant.cli import main

    bag = tmp_path / "in"
    _bag(bag, 10)
    out = tmp_path / "out"
    args = ["replay", str(bag), "--scenario", "scenario1", "--scan-topic", "/scan/front", "--scan-topic", "/scan/rear"]
    args += ["--stack", "attendant.io.ros2.stack:stop_stack", "--record", str(out), "--json"]
    assert main(args) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["frames"] == 10 and result["recorded_messages"] == 10 * 2 + 10 + 10 * 2
    cut = tmp_path / "cut.mcap"
    cut.write_bytes((out / "out_0.mcap").read_bytes()[:-200])
    assert main(["ros2", "recover", str(cut), str(tmp_path / "whole.mcap")]) == 0
    assert "50 messages recovered" in capsys.readouterr().out
    assert main(["replay", str(bag), "--stack", "nomodule:f", "--scenario", "scenario1"]) == 2
    assert "cannot import nomodule" in capsys.readouterr().err
    assert main(["replay", str(bag), "--scenario", "scenario1", "--mount", "front=1,2"]) == 2
    assert "FRAME=X,Y,YAW_DEG,HEIGHT" in capsys.readouterr().err
