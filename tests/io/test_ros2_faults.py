"""Faults between the two nodes: the simulator stops mid-run; the attendant's watchdog stops the robot."""

import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from dds_domain import free_domain

from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.attendant_node import AttendantNode, AttendantNodeConfig
from attendant.io.ros2.node import Node, NodeConfig
from attendant.io.ros2.stack import StackOutput
from attendant.types import Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


class _Cruise:
    """Always drives forward at 0.3 m/s."""

    def step(self, scans, odometry, stamp_s):
        return StackOutput(Twist2D(0.3, 0.0, 0.0))


def test_the_simulator_stopping_mid_run_stops_the_robot(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())
    domain = free_domain()
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "sim", "scenario1", "--duration", "1.0"]
    cmd += ["--domain-id", str(domain), "--wait-for-subscribers", "20", "--json"]
    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri()}
    sim = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    scenario = load_scenario(resolve_scenario("scenario1"))
    config = AttendantNodeConfig(input_timeout_s=0.3)
    node = AttendantNode(NodeConfig("attendant", domain), lambda g, s, c: _Cruise(), scenario.seats, config=config)
    base = Node(NodeConfig("base", domain))  # what the robot's base hears
    cmds: list[tuple[float, Twist2D]] = []
    base.subscribe("cmd_vel", msgs.Twist, lambda m: cmds.append((time.monotonic(), cv.twist_from_ros(m))))
    try:
        with caplog.at_level(logging.WARNING):
            deadline = time.monotonic() + 40
            while sim.poll() is None and time.monotonic() < deadline:
                node.spin(0.02)
                base.spin_once(0.0)
            out, err = sim.communicate(timeout=10)
            gone = time.monotonic()  # the simulator has stopped publishing
            while time.monotonic() < gone + 1.0:
                node.spin(0.02)
                base.spin_once(0.0)
    finally:
        if sim.poll() is None:
            sim.kill()
        node.close()
        base.close()
    assert sim.returncode == 0, err
    assert json.loads(out)["steps"] == 40 and node.summary.frames >= 35
    moving = [c for _, c in cmds if c.vx_mps > 0]
    assert len(moving) >= 35  # the robot was driving
    last_scan = max(node._heard_s.values())  # wall time the last scan arrived
    first_stop = min(t for t, c in cmds if t > last_scan and c == Twist2D())
    assert first_stop - last_scan < 0.15  # the target over DDS: stopped within 150 ms of wall time
    assert all(c == Twist2D() for t, c in cmds if t > first_stop)
    # and zero goes on at the control rate while the silence lasts (1 s: about 36 of them)
    assert sum(1 for t, _ in cmds if t > first_stop) >= 25
    assert caplog.text.count("stopping the robot: no scans for 100 ms") == 1


def test_the_attendant_node_stops_on_a_signal_even_with_sigint_ignored(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CYCLONEDDS_URI", CONFIG.as_uri())
    domain = free_domain()
    base = Node(NodeConfig("base", domain))
    cmds: list[Twist2D] = []
    sub = base.subscribe("cmd_vel", msgs.Twist, lambda m: cmds.append(cv.twist_from_ros(m)))
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "run", "--stack", "attendant.io.ros2.stack:stop_stack"]
    cmd += ["--scenario", "scenario1", "--domain-id", str(domain), "--json"]
    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri()}
    ignore = lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)  # noqa: E731 (as a background job of a script)
    node = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=ignore)
    try:
        assert node.stderr is not None
        for line in node.stderr:  # the node logs this when its stack is built, then it spins
            if "built the stack" in line:
                break
        _spin(base, lambda: bool(sub.matched_publications), 10.0)
        time.sleep(0.3)
        node.send_signal(signal.SIGINT)  # ignored by the shell's rule, then taken by the node's own handler
        out, err = node.communicate(timeout=10)
        _spin(base, lambda: bool(cmds), 2.0)
    finally:
        if node.poll() is None:
            node.kill()
        base.close()
    assert node.returncode == 0, err
    assert json.loads(out)["frames"] == 0
    assert cmds and cmds[-1] == Twist2D()  # the robot is stopped on the way out


def _spin(node: Node, condition, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition() and time.monotonic() < deadline:
        node.spin_once(0.02)


def test_ros2_sim_stops_on_a_signal_with_its_summary_and_a_complete_recording(tmp_path: Path) -> None:
    from attendant.io.recording import read_recording

    bag = tmp_path / "sim_rec"
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "sim", "scenario1", "--duration", "30", "--json"]
    cmd += ["--wait-for-attendant", "0"]  # nothing answers: start at once
    cmd += ["--domain-id", str(free_domain()), "--record", str(bag)]
    env = {**os.environ, "CYCLONEDDS_URI": CONFIG.as_uri()}
    ignore = lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)  # noqa: E731 (as a background job of a script)
    sim = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=ignore)
    try:
        assert sim.stderr is not None
        # signal once it runs (scans recorded), not during a start-up that a loaded machine makes slow
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and sum(f.stat().st_size for f in bag.glob("*.mcap")) < 200_000:
            time.sleep(0.2)
        time.sleep(1.0)
        sim.send_signal(signal.SIGINT)
        out, err = sim.communicate(timeout=20)
    finally:
        if sim.poll() is None:
            sim.kill()
    assert sim.returncode == 0, err
    summary = json.loads(out)
    assert summary["interrupted"] is True and 0 < summary["steps"] < 30 * 40
    meta = (bag / "metadata.yaml").read_text()
    count = sum(1 for _ in read_recording(bag))
    assert count == summary["recorded_messages"] > 0 and f"message_count: {count}" in meta
