"""The served attendant put together: controls, the loop, the web application and the Foxglove view.

:class:`Service` is what ``attendant serve`` runs in the foreground and what the tests and
``attendant bench serve`` run in the background (:meth:`Service.start_background`).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from attendant.serve.access import Access, access_for
from attendant.serve.app import ServeConfig, create_app
from attendant.serve.controls import Controls, Event
from attendant.serve.foxglove_live import FoxgloveLive
from attendant.serve.loop import ServedLoop
from attendant.serve.retreat import RetreatConfig
from attendant.serve.runner import LoopRunner
from attendant.serve.server import BackgroundServer, serve_forever
from attendant.world.scenario import Scenario

LOG = logging.getLogger("attendant.serve")


@dataclass(frozen=True)
class ServiceConfig:
    """How the attendant is served.

    Attributes:
        host, port: where the pages and the API listen (port 0: any free port).
        token: the control token (None: none on the loopback, a new one elsewhere).
        adaptive: the paper's "with" condition (False: follow only).
        seed: the first trial's seed; speed: simulated s per wall s (0: as fast as possible).
        repeat: start a new trial when one ends.
        page_hz: how often the pages get the state (Hz).
        foxglove_port: the Foxglove WebSocket port (None: no live view; 0: any free port).
        record: an MCAP file the Foxglove channels are also written to (None: none).
        events: a JSON-lines file every control event is appended to (None: none).
        retreat: the screen's "go away" parameters.
    """

    host: str = "127.0.0.1"
    port: int = 8080
    token: str | None = None
    adaptive: bool = True
    seed: int = 0
    speed: float = 1.0
    repeat: bool = False
    page_hz: float = 20.0
    foxglove_port: int | None = 8765
    record: Path | None = None
    events: Path | None = None
    retreat: RetreatConfig = field(default_factory=RetreatConfig)


class Service:
    """Everything of :class:`ServiceConfig` over one scenario, or over a given loop; :meth:`close` ends it all.

    Args:
        scenario: the simulated trial to run in-process (ignored when ``loop`` is given).
        config: how it is served.
        make_loop: makes the loop to serve instead, given :attr:`controls` (None: the in-process loop
            over ``scenario``).
    """

    def __init__(
        self,
        scenario: Scenario | None,
        config: ServiceConfig,
        make_loop: Callable[[Controls], ServedLoop] | None = None,
    ) -> None:
        self.config = config
        self.access: Access = access_for(config.host, config.token)
        self._events_file: IO[str] | None = None
        if config.events is not None:
            self._events_file = config.events.open("a", encoding="utf-8")
        self.foxglove: FoxgloveLive | None = None
        self.controls = Controls(sink=self._write_event)
        self.runner: ServedLoop
        if make_loop is not None:
            try:
                self.runner = make_loop(self.controls)
            except BaseException:
                if self._events_file is not None:
                    self._events_file.close()
                raise
        elif scenario is not None:
            self.runner = LoopRunner(
                scenario,
                config.adaptive,
                self.controls,
                seed=config.seed,
                speed=config.speed,
                repeat=config.repeat,
                retreat=config.retreat,
            )
        else:
            raise ValueError("a Service needs a scenario or a loop")
        world = self.runner.scenario
        self.app = create_app(self.runner, self.controls, self.access, ServeConfig(page_hz=config.page_hz))
        self.foxglove_port: int | None = None
        if config.foxglove_port is not None or config.record is not None:
            self.foxglove = FoxgloveLive(world.grid, tuple(world.seats), self.runner.scanners, self.runner.footprint_m)
            if config.foxglove_port is not None:
                self.foxglove_port = self.foxglove.serve(config.host, config.foxglove_port)
            if config.record is not None:
                self.foxglove.record(config.record)
            self.runner.add_hook(self.foxglove.frame)
        self._web: BackgroundServer | None = None

    def _write_event(self, event: Event) -> None:
        """Every control event to the ``--events`` file and the Foxglove ``/events`` channel (when there are)."""
        if self.foxglove is not None:
            self.foxglove.event(event)
        if self._events_file is not None:
            self._events_file.write(json.dumps(event.to_json()) + "\n")
            self._events_file.flush()

    def start_background(self, timeout_s: float = 60.0) -> str:
        """Start the loop and the web server in threads; wait for the first frame; returns the base URL."""
        self.runner.start()
        self._web = BackgroundServer(self.app, self.config.host, self.config.port).start()
        if not self.runner.wait_running(timeout_s):
            raise RuntimeError(f"the closed loop did not start: {self.runner.error or 'timed out'}")
        return self._web.url

    def run_foreground(self) -> None:
        """Start the loop and serve until interrupted."""
        self.runner.start()
        serve_forever(self.app, self.config.host, self.config.port)

    def close(self) -> None:
        """Stop the web server, the loop, the Foxglove view and the event file."""
        if self._web is not None:
            self._web.stop()
            self._web = None
        self.runner.close()
        if self.foxglove is not None:
            self.foxglove.close()
        if self._events_file is not None:
            self._events_file.close()
            self._events_file = None
