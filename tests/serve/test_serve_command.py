"""``attendant serve`` as a user runs it: a process, its printed addresses, Ctrl-C; and its user errors."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from serve_support import wait_for

from attendant.cli import main


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_serve_runs_until_interrupted_and_records(tmp_path: Path) -> None:
    port, fox = _free_port(), _free_port()
    events, record = tmp_path / "events.jsonl", tmp_path / "run.mcap"
    argv = [sys.executable, "-m", "attendant.cli", "serve", "scenario1", "--port", str(port)]
    argv += ["--foxglove-port", str(fox), "--events", str(events), "--record", str(record)]
    proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        assert proc.stderr is not None
        printed = "".join(proc.stderr.readline() for _ in range(3))
        assert f"operator page: http://localhost:{port}/operator" in printed
        assert f"robot screen:  http://localhost:{port}/screen" in printed
        assert f"Foxglove:      ws://127.0.0.1:{fox}" in printed

        def state() -> dict[str, object] | None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/state", timeout=2) as r:
                    out = json.loads(r.read())
                    return out if out.get("stamp_s") else None
            except OSError:
                return None

        wait_for(state, 120, "the served state", every_s=0.2)
        request = urllib.request.Request(f"http://127.0.0.1:{port}/api/stop", data=b"", method="POST")
        with urllib.request.urlopen(request, timeout=5) as r:
            assert json.loads(r.read())["ok"]
        wait_for(lambda: events.exists() and "stop_obeyed" in events.read_text(), 10, "stop_obeyed in the file")
        proc.send_signal(signal.SIGINT)
        assert proc.wait(30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
        if proc.stderr is not None:
            proc.stderr.close()
    kinds = [json.loads(line)["kind"] for line in events.read_text().splitlines()]
    assert kinds[:2] == ["stop", "stop_obeyed"]
    from mcap.reader import make_reader

    with record.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and "/target/state" in {c.topic for c in summary.channels.values()}


def test_a_port_in_use_is_a_user_error(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        assert main(["serve", "scenario1", "--port", str(port), "--no-foxglove"]) == 2
    err = capsys.readouterr().err
    assert f"--port {port} on 127.0.0.1: cannot listen there" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["serve", "nosuch"], "nosuch: scenario file does not exist"),
        (["serve", "scenario1", "--token", ""], "an empty token protects nothing"),
        (["serve", "scenario1", "--page-hz", "0"], "--page-hz must be in (0, 100]"),
        (["bench", "serve", "--seconds", "0.1"], "--seconds must be in [0.5, 600]"),
    ],
)
def test_user_errors_are_one_line(argv: list[str], says: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert says in err and len(err.strip().splitlines()) == 1


def test_a_bad_port_is_refused_by_the_parser(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["serve", "--port", "70000"])
    assert exc.value.code == 2
    assert "expected a port in 1..65535" in capsys.readouterr().err
