"""Replaying bags through a stack: frames grouped across scanners, mounts from tf_static, outputs recorded."""

import math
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


def _sim_recording(path: Path, frames: int, seats: bool) -> None:
    """A recording as `demo --record` writes one (map, four scans, odometry, outputs), with `/seats` if asked."""
    from attendant.io.recording import RunRecorder
    from attendant.io.ros2.seats import seats_to_ros
    from attendant.sim import SimEnv
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario("scenario1"))
    env = SimEnv(scenario)
    obs = env.reset(0)
    run = RunRecorder(McapRecorder.open(path))
    run.map(scenario.grid)
    if seats:
        run.recorder.write("seats", seats_to_ros(scenario.seats, cv.rosbags_family()), 0, QosProfile.LATCHED)
    for _ in range(frames):
        run.frame(obs.stamp_s, obs.scans, obs.odometry, StackOutput(Twist2D()))
        obs, _ = env.step(Twist2D())
    run.recorder.close()


def test_the_map_check_finds_the_robot_in_its_map_and_refuses_another_map() -> None:
    from attendant.io.ros2.map_check import check_map
    from attendant.sim import SimEnv
    from attendant.world.grid import OccupancyGrid
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario("scenario1"))
    obs = SimEnv(scenario).reset(0)
    start = scenario.robot_start
    good = check_map(scenario.grid, obs.scans, hint=start)
    assert good.matches and good.fraction > 0.9 and good.through < 0.02 and not good.ambiguous
    assert good.pose is not None and math.hypot(good.pose.x_m - start.x_m, good.pose.y_m - start.y_m) < 0.15
    assert abs(good.pose.yaw_rad - start.yaw_rad) < math.radians(4) and good.hint_fraction > 0.9
    # a 10 m x 10 m room with one wall across: no pose explains the corridor's scans
    room = np.zeros((200, 200), dtype=np.int8)
    room[[0, -1], :] = room[:, [0, -1]] = 100
    room[100, 20:120] = 100
    bad = check_map(OccupancyGrid(room, 0.05), obs.scans)
    assert not bad.matches and (bad.fraction < 0.8 or bad.through > 0.05)
    assert bad.as_dict()["matches"] is False


def test_a_project_recording_replays_without_flags_and_the_summary_says_what_the_stack_did(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture
) -> None:
    import json

    from attendant.cli import main
    from attendant.world.grid import OccupancyGrid, save_map

    bag = tmp_path / "trial"
    _sim_recording(bag, 80, seats=True)
    assert main(["replay", str(bag), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["scan_topics"] == ["/scan/front_shin", "/scan/rear_shin", "/scan/front_waist", "/scan/rear_waist"]
    assert result["odom_topic"] == "/odom" and result["map"]["source"] == f"{bag} /map"
    check = result["map"]["check"]
    assert check["matches"] is True and check["endpoint_fraction_near_occupied"] > 0.9
    assert result["seats"] == {"source": f"{bag} /seats", "count": 1}
    assert result["initial_pose"]["source"] == "map check"
    assert result["frames"] == 80 and result["scans"] == 320 and result["duration_s"] == pytest.approx(1.975)
    assert sum(result["states"].values()) == 80 and result["state_changes"][0] == [0.0, "initial"]
    assert result["tracks"]["max_at_once"] >= 1 and result["tracks"]["frames_with_tracks"] > 40
    assert result["commands"]["moving"] + result["commands"]["stopped"] == 80
    assert sum(result["lock_states"].values()) == 80 and result["target_locked_fraction"] > 0.5
    # Another map: replayed, with a warning that it does not match the scans.
    room = np.zeros((200, 200), dtype=np.int8)
    room[[0, -1], :] = room[:, [0, -1]] = 100
    save_map(OccupancyGrid(room, 0.05), tmp_path / "room.yaml")
    with caplog.at_level("WARNING", logger="attendant.replay"):
        assert main(["replay", str(bag), "--map", str(tmp_path / "room.yaml"), "--json"]) == 0
    other = json.loads(capsys.readouterr().out)
    assert other["map"]["check"]["matches"] is False and other["initial_pose"]["source"] == "none (global localisation)"
    assert "does not match the scans" in caplog.text
    # A recording without /map and without --map or --scenario: a clear error.
    bare = tmp_path / "bare"
    _bag(bare, 3)
    assert main(["replay", str(bare)]) == 2
    assert "the bag has no /map; give --map MAP.yaml or --scenario S" in capsys.readouterr().err
