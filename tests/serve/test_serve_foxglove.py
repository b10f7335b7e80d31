"""The Foxglove live view: a scripted Foxglove WebSocket client receives every channel; MCAP recording; the layout."""

from __future__ import annotations

import json
import urllib.request
from pathlib import Path

from serve_support import served, wait_for

from attendant.serve.app import STATIC
from attendant.serve.foxglove_client import FoxgloveClient
from attendant.serve.foxglove_live import RATES_HZ
from attendant.serve.layout import layout_json

SCANS = ("/scan/front_shin", "/scan/rear_shin", "/scan/front_waist", "/scan/rear_waist")
PERIODIC = (*SCANS, *(t for t in RATES_HZ if t != "/scan"))
TOPICS = (*PERIODIC, "/events")


def test_a_client_receives_every_channel(tmp_path: Path) -> None:
    record = tmp_path / "live.mcap"
    # scenario 1: the target sits within seconds, so the waiting position and its score map come too
    with served("scenario1", speed=3.0, foxglove_port=0, record=record) as (service, url):
        assert service.foxglove_port is not None
        client = FoxgloveClient("127.0.0.1", service.foxglove_port)
        try:
            assert client.subprotocol in ("foxglove.sdk.v1", "foxglove.websocket.v1")

            def all_arrived() -> bool:
                got = client.by_topic()
                return all(t in got and len(got[t].received_s) >= 3 for t in PERIODIC)

            wait_for(all_arrived, 90, f"three messages on each of {PERIODIC}", every_s=0.2)
            request = urllib.request.Request(f"{url}/api/stop", data=b"", method="POST")
            urllib.request.urlopen(request, timeout=5).close()
            wait_for(lambda: len(client.by_topic()["/events"].received_s) >= 2, 10, "stop and stop_obeyed on /events")
            assert client.by_topic()["/events"].last_json()["kind"] in ("stop", "stop_obeyed")
            got = client.by_topic()
            assert set(got) == set(TOPICS)
            schemas = {t: got[t].schema for t in TOPICS}
            assert all(schemas[t] == "foxglove.LaserScan" for t in SCANS)
            assert schemas["/map"] == schemas["/score_map"] == "foxglove.Grid"
            assert schemas["/tracks"] == schemas["/robot"] == "foxglove.SceneUpdate"
            assert schemas["/tf"] == "foxglove.FrameTransforms"
            state = got["/target/state"].last_json()
            assert got["/target/state"].encoding == "json"
            assert {"stamp_s", "target_id", "state", "lock", "action", "stopped_by"} <= set(state)
            # no channel faster than its rate (with slack for the clock of two threads)
            client.reset()
            wait_for(lambda: len(client.by_topic()["/map"].received_s) >= 3, 30, "three maps", every_s=0.2)
            for topic, log in client.by_topic().items():
                if topic == "/events":
                    continue
                nominal = RATES_HZ["/scan" if topic in SCANS else topic]
                assert log.rate_hz() <= 1.3 * nominal, (topic, log.rate_hz(), nominal)
        finally:
            client.close()
    from mcap.reader import make_reader

    with record.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    recorded = {c.topic for c in summary.channels.values()}
    assert recorded == set(TOPICS)


def test_the_shipped_layout_is_the_generated_one_and_names_the_channels() -> None:
    shipped = (STATIC / "foxglove_layout.json").read_text(encoding="utf-8")
    assert shipped == layout_json(), "regenerate: python -c 'from attendant.serve.layout import layout_json; ...'"
    text = json.dumps(json.loads(shipped))
    for topic in ("/map", "/score_map", *SCANS, "/plan", "/goal", "/waiting_position", "/target/state", "/events"):
        assert f'"{topic}' in text
