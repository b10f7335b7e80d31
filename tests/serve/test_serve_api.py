"""The REST API and the websocket against a real simulated trial (Starlette's ASGI test client)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest
from serve_support import served_app, wait_for

from attendant.serve.access import access_for, bearer, is_loopback
from attendant.serve.service import Service

# Starlette 1.x asks for httpx2 in its test client; it works with httpx, which the test extra pins
pytestmark = pytest.mark.filterwarnings("ignore:Using `httpx` with `starlette.testclient`")


@pytest.fixture(scope="module")
def trial() -> Iterator[tuple[Service, Any]]:
    """Scenario 2 (the target and a bystander beside the chair) at twice real time, adaptive."""
    with served_app("scenario2", speed=2.0) as pair:
        yield pair


def _state(client: Any) -> dict[str, Any]:
    response = client.get("/api/state")
    assert response.status_code == 200
    return dict(response.json())


def test_state_has_the_documented_fields_and_moves(trial: tuple[Service, Any]) -> None:
    _, client = trial
    first = _state(client)
    for key in ("stamp_s", "robot", "people", "target_id", "target_state", "action", "stopped_by"):
        assert key in first
    assert set(first["robot"]) == {"x_m", "y_m", "yaw_rad"}
    later = wait_for(
        lambda: (s := _state(client))["stamp_s"] > first["stamp_s"] + 2.0 and s["people"] and s, 60, "2 s of sim time"
    )
    assert later["phase"] == "running"
    person = later["people"][0]
    assert {"id", "x_m", "y_m", "state"} <= set(person)
    assert later["target_id"] in {p["id"] for p in later["people"]}
    assert later["target_state"] in ("initial", "walking", "standing", "sitting")
    moved = math.hypot(later["robot"]["x_m"] - first["robot"]["x_m"], later["robot"]["y_m"] - first["robot"]["y_m"])
    walked = next(p for p in later["true_people"] if p["target"])
    assert moved > 0.2 or walked["state"] == "sitting"  # the robot followed the walking target


def test_stop_forces_zero_within_a_cycle_and_resume_lifts_it(trial: tuple[Service, Any]) -> None:
    service, client = trial
    assert client.post("/api/stop").json() == {"ok": True, "action": "stop"}
    obeyed = wait_for(
        lambda: [e for e in client.get("/api/events").json()["events"] if e["kind"] == "stop_obeyed"], 10, "stop_obeyed"
    )[-1]
    stop = [e for e in client.get("/api/events").json()["events"] if e["kind"] == "stop"][-1]
    assert obeyed["wall_s"] >= stop["wall_s"]
    frame = wait_for(
        lambda: (f := service.runner.latest()) and f.truth.stamp_s > obeyed["stamp_s"] and f, 10, "a frame"
    )
    assert frame.cmd.vx_mps == frame.cmd.vy_mps == frame.cmd.wz_radps == 0.0
    state = _state(client)
    assert state["stopped_by"] == "software stop" and state["software_stop"]
    wait_for(lambda: _state(client)["robot_speed_mps"] < 0.02, 20, "the robot at rest")
    assert client.post("/api/resume").json()["ok"]
    wait_for(lambda: _state(client)["stopped_by"] != "software stop", 10, "the stop lifted")
    assert not _state(client)["software_stop"]


def test_pause_freezes_the_simulation_and_start_runs_it(trial: tuple[Service, Any]) -> None:
    _, client = trial
    assert client.post("/api/pause").json()["ok"]
    paused = wait_for(lambda: (s := _state(client))["phase"] == "paused" and s, 10, "paused")
    frozen = wait_for(lambda: _state(client)["stamp_s"] == paused["stamp_s"] or None, 1.0, "no advance")
    assert frozen
    assert client.post("/api/start").json()["ok"]
    wait_for(lambda: _state(client)["stamp_s"] > paused["stamp_s"], 10, "running again")


def test_choosing_a_person_changes_the_target(trial: tuple[Service, Any]) -> None:
    service, client = trial
    both = wait_for(
        lambda: (s := _state(client))["target_id"] is not None and len(s["people"]) >= 2 and s, 60, "two tracks"
    )
    other = next(p for p in both["people"] if p["id"] != both["target_id"])
    reply = client.post("/api/target", json={"id": other["id"]})
    assert reply.status_code == 200 and reply.json()["target_id"] == other["id"]
    wait_for(lambda: _state(client)["target_id"] == other["id"], 10, f"target {other['id']}")
    # a tap near a person (map coordinates) picks them
    now = _state(client)
    back = next(p for p in now["people"] if p["id"] != other["id"])
    reply = client.post("/api/target", json={"x_m": back["x_m"] + 0.2, "y_m": back["y_m"]})
    assert reply.status_code == 200 and reply.json()["target_id"] == back["id"]
    wait_for(lambda: _state(client)["target_id"] == back["id"], 10, f"target {back['id']} again")
    assert service.runner.phase == "running"


@pytest.mark.parametrize(
    ("body", "status", "says"),
    [
        ({"x_m": -50.0, "y_m": -50.0}, 404, "empty floor"),
        ({"id": 999999}, 404, "no tracked person with id 999999"),
        ({"id": "one"}, 400, "integer track id"),
        ({"id": True}, 400, "integer track id"),
        ({"x_m": "nan", "y_m": 1.0}, 400, "finite"),
        ({}, 400, "give 'id'"),
    ],
)
def test_bad_target_requests_are_refused_and_the_loop_runs_on(
    trial: tuple[Service, Any], body: dict[str, Any], status: int, says: str
) -> None:
    service, client = trial
    before = _state(client)["stamp_s"]
    reply = client.post("/api/target", json=body)
    assert reply.status_code == status
    assert says in reply.json()["error"]
    refused = [e for e in client.get("/api/events").json()["events"] if e["kind"] == "refused"]
    assert refused and says in refused[-1]["reason"]
    wait_for(lambda: _state(client)["stamp_s"] > before, 10, "the loop running")
    assert service.runner.phase == "running"


@pytest.mark.parametrize(
    ("path", "content", "status"),
    [
        ("/api/target", b"{not json", 400),
        ("/api/target", b"[1, 2]", 400),
        ("/api/screen", b'{"request": "dance"}', 400),
        ("/api/launch", b"", 404),
        ("/api/stop", b"x" * 5000, 413),
    ],
)
def test_malformed_bodies_get_a_status_not_a_crash(
    trial: tuple[Service, Any], path: str, content: bytes, status: int
) -> None:
    service, client = trial
    reply = client.post(path, content=content, headers={"Content-Type": "application/json"})
    assert reply.status_code == status
    assert reply.json()["ok"] is False and reply.json()["error"]
    assert service.runner.phase == "running"


def test_screen_requests_are_recorded_and_shown(trial: tuple[Service, Any]) -> None:
    _, client = trial
    assert client.post("/api/screen?source=screen", json={"request": "call_staff"}).json()["ok"]
    assert _state(client)["staff_called"]
    assert client.post("/api/screen?source=screen", json={"request": "cancel_call"}).json()["ok"]
    assert not _state(client)["staff_called"]
    kinds = [(e["kind"], e["source"]) for e in client.get("/api/events").json()["events"]]
    assert ("call_staff", "screen") in kinds and ("cancel_call", "screen") in kinds


def test_websocket_pushes_state_and_survives_bad_messages(trial: tuple[Service, Any]) -> None:
    service, client = trial
    with client.websocket_connect("/ws") as ws:
        assert ws.receive_json()["type"] == "state"
        ws.send_text("this is not json")
        replies = [ws.receive_json() for _ in range(6)]
        errors = [r for r in replies if r["type"] == "error"]
        assert errors and "not JSON" in errors[0]["error"]
        ws.send_json({"no": "action"})
        ws.send_json({"action": "fly"})
        ws.send_json({"action": "stop"})
        seen: list[dict[str, Any]] = []
        while not any(r.get("type") == "reply" and r.get("action") == "stop" for r in seen):
            seen.append(ws.receive_json())
        assert any(r["type"] == "error" and "'action'" in r["error"] for r in seen)
        fly = [r for r in seen if r.get("action") == "fly"]
        assert fly and fly[0]["ok"] is False and fly[0]["status"] == 404
        assert next(r for r in seen if r.get("action") == "stop")["ok"] is True
        ws.send_json({"action": "resume"})
    # the client went away mid-run: recorded, the loop goes on
    wait_for(
        lambda: any(e["kind"] == "disconnect" for e in client.get("/api/events").json()["events"]), 10, "disconnect"
    )
    before = _state(client)["stamp_s"]
    wait_for(lambda: _state(client)["stamp_s"] > before, 10, "the loop running")
    assert service.runner.phase == "running"


def test_pages_map_and_score_map_are_served(trial: tuple[Service, Any]) -> None:
    _, client = trial
    for path, mark in (("/operator", '<canvas id="map"'), ("/screen", 'id="btn-call"')):
        page = client.get(path)
        assert page.status_code == 200 and mark in page.text
    assert client.get("/static/operator.js").status_code == 200
    assert client.get("/", follow_redirects=False).status_code in (302, 307)
    png = client.get("/api/map.png")
    assert png.status_code == 200 and png.content[:8] == b"\x89PNG\r\n\x1a\n"
    info = client.get("/api/map").json()
    assert info["extent_m"][1] > info["extent_m"][0] and info["seats"]
    score = client.get("/api/scoremap.png")
    assert score.status_code in (200, 404)


def test_go_away_backs_off_from_the_seated_person() -> None:
    with served_app("scenario1", speed=4.0) as (service, client):
        seated = wait_for(
            lambda: (s := _state(client))["target_state"] == "sitting" and s["waiting_position"] and s, 90, "seated"
        )
        assert client.post("/api/screen?source=screen", json={"request": "go_away"}).json()["ok"]
        target = next(p for p in seated["people"] if p["id"] == seated["target_id"])

        def distance() -> float:
            s = _state(client)
            return math.hypot(s["robot"]["x_m"] - target["x_m"], s["robot"]["y_m"] - target["y_m"])

        start = distance()
        far = wait_for(lambda: distance() >= 1.7, 60, "the robot 1.7 m or farther from the person")
        assert far and distance() > start
        state = _state(client)
        assert state["go_away"] and state["override"].startswith("go away")
        assert client.post("/api/screen?source=screen", json={"request": "come_back"}).json()["ok"]
        assert not _state(client)["go_away"]
        assert service.runner.phase == "running"


def test_a_token_is_needed_for_control_when_the_server_has_one() -> None:
    with served_app("scenario1", speed=1.0, token="s3cret") as (_, client):
        assert client.post("/api/stop").status_code == 401
        assert "token" in client.post("/api/stop").json()["error"]
        assert client.post("/api/stop", headers={"X-Attendant-Token": "wrong"}).status_code == 401
        assert client.post("/api/stop", headers={"X-Attendant-Token": "s3cret"}).status_code == 200
        assert client.post("/api/resume", headers={"Authorization": "Bearer s3cret"}).status_code == 200
        assert client.post("/api/resume?token=s3cret").status_code == 200
        assert client.get("/api/state").status_code == 200  # reading needs none
        assert client.get("/api/map").json()["token_required"]
        with client.websocket_connect("/ws") as ws:
            ws.send_json({"action": "stop", "token": "nope"})
            reply = next(r for r in iter(ws.receive_json, None) if r["type"] == "reply")
            assert reply["status"] == 401 and not reply["ok"]
            ws.send_json({"action": "stop", "token": "s3cret"})
            reply = next(r for r in iter(ws.receive_json, None) if r["type"] == "reply")
            assert reply["ok"]


def test_access_policy() -> None:
    assert access_for("127.0.0.1", None).token is None
    assert access_for("localhost", None).token is None
    assert access_for("::1", None).token is None
    made = access_for("0.0.0.0", None)
    assert made.token is not None and len(made.token) >= 16 and made.required
    assert not made.allows(None) and not made.allows("x") and made.allows(made.token)
    assert access_for("127.0.0.1", "t").allows("t") and not access_for("127.0.0.1", "t").allows(None)
    assert is_loopback("127.0.0.5") and not is_loopback("192.168.1.2") and not is_loopback("example.org")
    assert bearer("Bearer abc") == "abc" and bearer("Basic abc") is None and bearer(None) is None
    with pytest.raises(ValueError, match="empty"):
        access_for("0.0.0.0", "")
