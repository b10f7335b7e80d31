"""The attendant node's localiser on the wire: an initial pose in, the pose estimate and map -> odom out."""

import logging
import math
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from dds_domain import free_domain

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.attendant_node import AttendantNode, AttendantNodeConfig
from attendant.io.ros2.node import Node, NodeConfig
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.stack import load_stack_factory
from attendant.sim import SimEnv
from attendant.types import Pose2D, Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


def test_initial_pose_and_initialpose_move_the_estimate_published_with_map_to_odom(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())
    domain = free_domain()
    scenario = load_scenario(resolve_scenario("scenario1"))
    env = SimEnv(scenario)
    obs = env.reset(2)
    fam = msgs.idl_family()
    start = scenario.robot_start
    config = AttendantNodeConfig(initial_pose=start)
    node = AttendantNode(
        NodeConfig("attendant", domain),
        load_stack_factory("attendant.system:build_stack"),
        scenario.seats,
        None,
        config,
    )
    robot = Node(NodeConfig("robot", domain))
    poses: list[tuple[Pose2D, np.ndarray]] = []
    tfs: list[cv.FrameTransform] = []
    robot.subscribe("robot_pose", msgs.PoseWithCovarianceStamped, lambda m: poses.append(_pose(m)))
    robot.subscribe("tf", msgs.TFMessage, lambda m: tfs.extend(cv.tf_message_from_ros(m)), QosProfile.TF)
    scan_pubs = {
        s.frame_id: robot.publisher(f"scan/{s.frame_id}", msgs.LaserScan, QosProfile.SENSOR_DATA) for s in obs.scans
    }
    odom_pub = robot.publisher("odom", msgs.Odometry, QosProfile.SENSOR_DATA)
    initial = robot.publisher("initialpose", msgs.PoseWithCovarianceStamped)
    tf_static = robot.publisher("tf_static", msgs.TFMessage, QosProfile.LATCHED)
    tf_static.publish(
        cv.tf_message_to_ros(
            [cv.FrameTransform(0.0, "base_link", s.frame_id, s.mount, s.height_m) for s in obs.scans], fam
        )
    )
    try:
        with caplog.at_level(logging.INFO):
            node.set_map(scenario.grid)
            deadline = time.monotonic() + 10
            while not all(p.matched_subscriptions for p in scan_pubs.values()) or not initial.matched_subscriptions:
                assert time.monotonic() < deadline, "discovery did not complete"
                node.spin(0.01)
                robot.spin_once(0.0)

            def frames(n: int) -> None:
                nonlocal obs
                for _ in range(n):
                    odom_pub.publish(cv.odometry_to_ros(obs.odometry, fam))
                    for s in obs.scans:
                        scan_pubs[s.frame_id].publish(cv.laser_scan_to_ros(s, fam, env.dt_s))
                    end = time.monotonic() + 0.2
                    before = node.summary.frames
                    while node.summary.frames == before and time.monotonic() < end:
                        node.spin(0.005)
                    obs, _ = env.step(Twist2D(0.2, 0.0, 0.05))
                    robot.spin_once(0.01)

            frames(10)
            truth = env.truth().robot
            assert node.summary.frames == 10 and len(poses) >= 9 and len(tfs) >= 9
            est, cov = poses[-1]
            assert est.distance_to(truth) < 0.25  # started at the given pose, not globally
            assert cov[0, 0] > 0 and cov[2, 2] > 0 and np.allclose(cov, cov.T)
            tf = tfs[-1]
            assert (tf.parent_frame, tf.child_frame) == ("map", "odom")
            # map -> odom composed with the odometry of the frame is the estimate
            odom_pose = obs.odometry.pose
            assert tf.pose.compose(odom_pose).distance_to(est) < 0.02  # odometry is one 5 mm step newer

            # RViz's "2D Pose Estimate": the localiser restarts around the given pose.
            given = Pose2D(truth.x_m + 1.5, truth.y_m, truth.yaw_rad)
            cov6 = np.diag([0.01, 0.01, 0, 0, 0, 0.003])
            msg = cv.pose_with_covariance_stamped_to_ros(given, cov6[np.ix_((0, 1, 5), (0, 1, 5))], 0.0, "map", fam)
            initial.publish(msg)
            wrong = cv.pose_with_covariance_stamped_to_ros(given, None, 0.0, "odom", fam)
            initial.publish(wrong)
            poses.clear()
            frames(1)
            assert "localisation restarted at x=" in caplog.text
            assert "initial pose is in frame 'odom'" in caplog.text
            assert poses and poses[-1][0].distance_to(given) < 0.4
    finally:
        node.close()
        robot.close()


def _pose(msg: msgs.PoseWithCovarianceStamped) -> tuple[Pose2D, np.ndarray]:
    assert msg.header.frame_id == "map" and math.isfinite(msg.header.stamp.sec)
    return cv.pose_with_covariance_stamped_from_ros(msg)
