"""What the serve tests share: a served trial in the background and waiting for a condition."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from attendant.serve.service import Service, ServiceConfig
from attendant.world.scenario import load_scenario, resolve_scenario


def wait_for(condition: Callable[[], Any], timeout_s: float, what: str, every_s: float = 0.05) -> Any:
    """Poll ``condition`` until it returns something true (returned) or fail after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(every_s)


@contextmanager
def served(scenario: str = "scenario2", **options: Any) -> Iterator[tuple[Service, str]]:
    """A :class:`Service` on a free port, started in the background; yields it and its base URL."""
    config = ServiceConfig(**{"port": 0, "foxglove_port": None, "speed": 2.0, **options})
    service = Service(load_scenario(resolve_scenario(scenario)), config)
    try:
        url = service.start_background(timeout_s=120.0)
        yield service, url
    finally:
        service.close()


@contextmanager
def served_app(scenario: str = "scenario2", **options: Any) -> Iterator[tuple[Service, Any]]:
    """A :class:`Service` whose loop runs, with Starlette's ASGI test client on its application (no socket)."""
    from starlette.testclient import TestClient

    config = ServiceConfig(**{"port": 0, "foxglove_port": None, "speed": 2.0, **options})
    service = Service(load_scenario(resolve_scenario(scenario)), config)
    try:
        service.runner.start()
        assert service.runner.wait_running(120.0), service.runner.error
        with TestClient(service.app) as client:
            yield service, client
    finally:
        service.close()
