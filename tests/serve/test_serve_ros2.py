"""Serving beside the attendant's ROS 2 node over DDS: the simulator node in a subprocess, the node and the server here.

The simulator node (``attendant ros2 sim scenario2``, real time) and the served attendant node
(:class:`~attendant.serve.ros2_loop.NodeLoop`) share a test domain; a third node plays the
robot's base and hears ``cmd_vel`` and the simulator's ``ground_truth/robot``. The API is
driven with Starlette's ASGI test client: the state follows the node's cycles, the robot and
the people move, a software stop makes the node's ``cmd_vel`` zero and the robot come to rest,
a chosen person becomes the target.
"""

from __future__ import annotations

import math
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")
pytest.importorskip("starlette", reason="the serve extra is not installed (pip install -e '.[serve]')")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))  # the DDS domains the ROS 2 tests share

from dds_domain import free_domain
from serve_support import wait_for

from attendant.io.ros2.attendant_node import AttendantNodeConfig
from attendant.io.ros2.node import NodeConfig
from attendant.serve.bench_ros2 import BaseEars
from attendant.serve.controls import Controls
from attendant.serve.ros2_loop import NodeLoop
from attendant.serve.service import Service, ServiceConfig
from attendant.types import Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario

pytestmark = pytest.mark.filterwarnings("ignore:Using `httpx` with `starlette.testclient`")

CONFIG = Path(__file__).resolve().parents[2] / "config" / "cyclonedds-loopback.xml"


@pytest.fixture(scope="module")
def beside_node() -> Iterator[tuple[Service, Any, BaseEars, subprocess.Popen[str]]]:
    """Scenario 2 over DDS: the simulator node (real time), the served attendant node and the base's ears."""
    from starlette.testclient import TestClient

    domain = free_domain()
    saved = os.environ.get("CYCLONEDDS_URI")
    os.environ["CYCLONEDDS_URI"] = CONFIG.as_uri()
    scenario = load_scenario(resolve_scenario("scenario2"))
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "sim", "scenario2", "--domain-id", str(domain)]
    cmd += ["--no-map-tf", "--wait-for-subscribers", "30", "--wait-for-attendant", "90", "--duration", "90", "--json"]
    sim = subprocess.Popen(cmd, env=dict(os.environ), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    base = BaseEars(domain)
    node_config = AttendantNodeConfig(initial_pose=scenario.robot_start, frame_window_s=0.1)

    def loop(controls: Controls) -> NodeLoop:
        return NodeLoop(NodeConfig("attendant", domain), controls, True, scenario, node_config)

    service = Service(None, ServiceConfig(port=0, foxglove_port=None), loop)
    try:
        service.runner.start()
        assert service.runner.wait_running(120.0), service.runner.error
        with TestClient(service.app) as client:
            yield service, client, base, sim
    finally:
        service.close()
        base.close()
        if sim.poll() is None:
            sim.terminate()
        try:
            sim.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            sim.kill()
        if saved is None:
            os.environ.pop("CYCLONEDDS_URI", None)
        else:
            os.environ["CYCLONEDDS_URI"] = saved


def _state(client: Any) -> dict[str, Any]:
    response = client.get("/api/state")
    assert response.status_code == 200
    return dict(response.json())


def _events(client: Any, kind: str) -> list[dict[str, Any]]:
    return [e for e in client.get("/api/events").json()["events"] if e["kind"] == kind]


def test_the_state_follows_the_node_and_the_robot_and_people_move(beside_node: Any) -> None:
    service, client, _, _ = beside_node
    first = _state(client)
    assert first["phase"] == "running" and first["scenario"] == "scenario2" and first["true_people"] == []
    for key in ("stamp_s", "robot", "people", "target_id", "target_state", "action", "stopped_by"):
        assert key in first
    later = wait_for(
        lambda: (s := _state(client))["stamp_s"] > first["stamp_s"] + 2.0 and s["people"] and s, 60, "2 s of frames"
    )
    assert later["robot_estimate"] is not None and later["target_id"] in {p["id"] for p in later["people"]}
    moved = math.hypot(later["robot"]["x_m"] - first["robot"]["x_m"], later["robot"]["y_m"] - first["robot"]["y_m"])
    assert moved > 0.2  # the robot followed the walking target, as the node's estimate says
    target = next(p for p in later["people"] if p["id"] == later["target_id"])
    before = next((p for p in first["people"] if p["id"] == target["id"]), None)
    assert before is None or math.hypot(target["x_m"] - before["x_m"], target["y_m"] - before["y_m"]) > 0.2
    with client.websocket_connect("/ws") as ws:  # the pages' pushes come from the node's cycles too
        pushed = ws.receive_json()
    assert pushed["type"] == "state" and pushed["stamp_s"] >= later["stamp_s"]
    assert service.runner.latest().truth is None  # a ROS 2 graph has no ground truth


def test_a_software_stop_makes_the_node_publish_zero_and_the_robot_rest(
    beside_node: Any, caplog: pytest.LogCaptureFixture
) -> None:
    service, client, base, _ = beside_node
    wait_for(lambda: _state(client)["robot_speed_mps"] > 0.1, 60, "the robot driving")
    frames = service.runner.node.summary.frames
    with caplog.at_level("INFO", logger="attendant.serve"):
        assert client.post("/api/stop").json() == {"ok": True, "action": "stop"}
        stop = _events(client, "stop")[-1]
        obeyed = wait_for(lambda: [e for e in _events(client, "stop_obeyed") if e["wall_s"] >= stop["wall_s"]], 5, "")
    assert any("stop_obeyed from loop at" in r.getMessage() for r in caplog.records)  # logged with its time
    assert obeyed[0]["after_ms"] >= 0.0
    # the base hears a zero command, and from then on only zeros, while the node keeps running its frames
    zero = wait_for(lambda: [c for c in base.cmds_since(stop["wall_s"]) if c[1] == Twist2D()], 5, "a zero cmd_vel")
    time.sleep(1.5)
    after = base.cmds_since(zero[0][0])
    assert len(after) >= 10 and all(c == Twist2D() for _, c in after)
    assert service.runner.node.summary.frames > frames + 10
    assert _state(client)["stopped_by"] == "software stop"
    wait_for(lambda: base.moved_since(time.time() - 0.5) < 0.01, 10, "the simulated robot at rest")
    assert client.post("/api/resume").json()["ok"]
    resumed = time.time()
    wait_for(lambda: _state(client)["stopped_by"] != "software stop", 10, "the stop lifted")
    assert not _state(client)["software_stop"]
    # the attendant commands again (a nonzero cmd_vel), unless it has reached the seated target and holds
    wait_for(
        lambda: any(c != Twist2D() for _, c in base.cmds_since(resumed)) or _state(client)["target_state"] == "sitting",
        20,
        "the attendant commanding again",
    )


def test_choosing_a_person_relocks_the_target(beside_node: Any) -> None:
    service, client, _, _ = beside_node
    both = wait_for(
        lambda: (s := _state(client))["target_id"] is not None and len(s["people"]) >= 2 and s, 60, "two tracks"
    )
    other = next(p for p in both["people"] if p["id"] != both["target_id"])
    reply = client.post("/api/target", json={"id": other["id"]})
    assert reply.status_code == 200 and reply.json()["target_id"] == other["id"]
    wait_for(lambda: _state(client)["target_id"] == other["id"], 10, f"target {other['id']}")
    assert _state(client)["lock"] in ("locked", "coasting")
    reply = client.post("/api/target", json={"x_m": -50.0, "y_m": -50.0})
    assert reply.status_code == 404 and "empty floor" in reply.json()["error"]
    assert service.runner.phase == "running"


def test_serve_ros2_refuses_the_simulator_options_and_a_graph_without_a_map(capsys: pytest.CaptureFixture[str]) -> None:
    from attendant.cli import main

    assert main(["serve", "--ros2", "--speed", "2"]) == 2
    assert "--speed is for the in-process simulator, not --ros2" in capsys.readouterr().err
    assert main(["serve", "--ros2", "--config", "/nonexistent/attendant.yaml"]) == 2
    assert "no such configuration file" in capsys.readouterr().err
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    argv = ["serve", "--ros2", "--domain-id", str(free_domain()), "--wait-for-map", "0.5", "--port", str(port)]
    assert main([*argv, "--no-foxglove"]) == 2  # nobody publishes /map on that domain
    assert "no map on /map within 0.5 s" in capsys.readouterr().err
