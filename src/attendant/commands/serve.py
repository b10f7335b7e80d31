"""``attendant serve`` (the operator page, the robot's screen, the REST API and the Foxglove view) and ``attendant bench serve``.

``attendant serve SCENARIO`` serves a simulated trial run in-process; ``attendant serve --ros2
[SCENARIO]`` runs the attendant's ROS 2 node (as ``attendant ros2 run`` does) and serves it,
on the robot's graph or beside ``attendant ros2 sim`` (docs/serve.md).
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from attendant.commands.common import Command, emit, jsonable, seed
from attendant.commands.ros2_support import add_address_options, add_attendant_node_options
from attendant.errors import AttendantError

if TYPE_CHECKING:
    from attendant.serve.controls import Controls
    from attendant.serve.loop import ServedLoop
    from attendant.serve.service import ServiceConfig

DEFAULT_SCENARIO = "scenario4"
"""The scenario ``attendant serve`` runs without one: the bench with a bystander."""


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port in 1..65535, got {value}")
    return value


def _check_free(host: str, port: int, what: str) -> None:
    """A user error when ``host:port`` cannot be bound (in use, or an address not of this machine)."""
    import socket

    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except OSError as exc:
        raise AttendantError(f"--host {host}: {exc}") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(address)
        except OSError as exc:
            raise AttendantError(f"{what} {port} on {host}: cannot listen there ({exc.strerror})") from None


def _speed(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text}") from None
    if not 0.0 <= value <= 1000.0:
        raise argparse.ArgumentTypeError(f"expected 0 (as fast as possible) to 1000, got {value}")
    return value


def _add_serve_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        nargs="?",
        default=None,
        help=f"scenario YAML file, or a shipped name (default {DEFAULT_SCENARIO}; with --ros2: the map and seats "
        "from it now, else from /map and /seats)",
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    parser.add_argument("--port", type=_port, default=8080, help="port of the pages and the API (default 8080)")
    parser.add_argument(
        "--token", help="token control actions need (default: none on 127.0.0.1, a new one printed elsewhere)"
    )
    condition = parser.add_mutually_exclusive_group()
    condition.add_argument("--adaptive", dest="adaptive", action="store_true", default=True, help="adapt (default)")
    condition.add_argument("--follow-only", dest="adaptive", action="store_false", help="follow only (no recognition)")
    parser.add_argument("--seed", type=seed, default=None, help="the first trial's seed (default 0)")
    parser.add_argument(
        "--speed", type=_speed, default=None, help="simulated seconds per second (default 1: real time; 0: flat out)"
    )
    parser.add_argument("--repeat", action="store_true", help="start a new trial whenever one ends")
    parser.add_argument(
        "--page-hz", type=float, default=20.0, help="state updates to the pages per second (default 20)"
    )
    parser.add_argument("--foxglove-port", type=_port, default=8765, help="Foxglove WebSocket port (default 8765)")
    parser.add_argument("--no-foxglove", action="store_true", help="no Foxglove live view")
    parser.add_argument(
        "--record", type=Path, metavar="FILE.mcap", help="also write the Foxglove channels to this MCAP file"
    )
    parser.add_argument(
        "--events", type=Path, metavar="FILE.jsonl", help="append every control event to this JSON-lines file"
    )
    ros = parser.add_argument_group("beside the ROS 2 node (--ros2; the ros2 extra)")
    ros.add_argument(
        "--ros2",
        action="store_true",
        help="run the attendant's ROS 2 node (as 'attendant ros2 run') on the DDS graph and serve it, instead of "
        "the in-process simulator",
    )
    add_address_options(ros)
    add_attendant_node_options(ros)
    ros.add_argument("--config", type=Path, default=None, help="the attendant's configuration file (YAML)")
    ros.add_argument(
        "--wait-for-map",
        type=float,
        default=60.0,
        metavar="S",
        help="without SCENARIO, how long to wait for /map before giving up (wall s, default 60)",
    )


def _service_config(args: argparse.Namespace) -> ServiceConfig:
    from attendant.serve.service import ServiceConfig

    if not 0.0 < args.page_hz <= 100.0:
        raise AttendantError(f"--page-hz must be in (0, 100], got {args.page_hz}")
    return ServiceConfig(
        host=args.host,
        port=args.port,
        token=args.token,
        adaptive=args.adaptive,
        seed=0 if args.seed is None else args.seed,
        speed=1.0 if args.speed is None else args.speed,
        repeat=args.repeat,
        page_hz=args.page_hz,
        foxglove_port=None if args.no_foxglove else args.foxglove_port,
        record=args.record,
        events=args.events,
    )


def _need_extra() -> None:
    try:
        import foxglove  # noqa: F401
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as exc:
        raise AttendantError(f"attendant serve needs the serve extra: pip install -e '.[serve]' ({exc})") from None


def _logging() -> None:
    if not logging.getLogger().handlers:
        logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")


def _node_loop(args: argparse.Namespace) -> Callable[[Controls], ServedLoop]:
    """What ``--ros2`` serves: the attendant's node on the graph the options name (checked now)."""
    from attendant.commands.ros2_support import node_config, require_cyclonedds

    require_cyclonedds()
    for option, value in (("--seed", args.seed), ("--speed", args.speed), ("--repeat", args.repeat or None)):
        if value is not None:
            raise AttendantError(f"{option} is for the in-process simulator, not --ros2 (the graph keeps its own time)")
    if args.config is not None:
        if not args.config.exists():
            raise AttendantError(f"{args.config}: no such configuration file")
        from attendant.system.config import load_config

        load_config(args.config)  # the stack is built only when the map arrives: check the file now
    if not (math.isfinite(args.wait_for_map) and args.wait_for_map > 0):
        raise AttendantError(f"--wait-for-map must be a number of seconds > 0, got {args.wait_for_map}")
    from attendant.io.ros2.attendant_node import DEFAULT_SCAN_TOPICS, AttendantNodeConfig
    from attendant.serve.ros2_loop import NodeLoop
    from attendant.types import Pose2D
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario(args.scenario)) if args.scenario is not None else None
    try:
        config = AttendantNodeConfig(
            scan_topics=tuple(args.scan_topic or DEFAULT_SCAN_TOPICS),
            initial_pose=Pose2D(*args.initial_pose) if args.initial_pose is not None else None,
            publish_tf=not args.no_tf,
        )
    except ValueError as exc:
        raise AttendantError(str(exc)) from None
    graph = node_config("attendant", args)

    def make(controls: Controls) -> ServedLoop:
        loop = NodeLoop(graph, controls, args.adaptive, scenario, config, args.config)
        loop.start()
        if scenario is None:
            print(f"waiting for /map on ROS 2 domain {graph.domain_id} ...", file=sys.stderr)
            if not loop.wait_world(args.wait_for_map):
                loop.close()
                raise AttendantError(f"no map on /map within {args.wait_for_map:g} s (domain {graph.domain_id})")
        return loop

    return make


def _run_serve(args: argparse.Namespace) -> int:
    _need_extra()
    from attendant.serve.service import Service
    from attendant.world.scenario import load_scenario, resolve_scenario

    if args.token is not None and not args.token:
        raise AttendantError("--token: an empty token protects nothing")
    config = _service_config(args)
    make_loop = _node_loop(args) if args.ros2 else None
    scenario = None if args.ros2 else load_scenario(resolve_scenario(args.scenario or DEFAULT_SCENARIO))
    _check_free(config.host, config.port, "--port")
    if config.foxglove_port is not None:
        _check_free(config.host, config.foxglove_port, "--foxglove-port")
    if args.ros2:  # the node's log from its start (the map, the stack's build, the target lock)
        _logging()
    try:
        service = Service(scenario, config, make_loop)
    except OSError as exc:
        raise AttendantError(f"cannot start: {exc}") from None
    query = f"?token={service.access.token}" if service.access.token is not None else ""
    base = f"http://{'localhost' if config.host in ('127.0.0.1', '::1') else config.host}:{config.port}"
    print(f"operator page: {base}/operator{query}", file=sys.stderr)
    print(f"robot screen:  {base}/screen{query}", file=sys.stderr)
    if service.foxglove_port is not None:
        print(
            f"Foxglove:      ws://{config.host}:{service.foxglove_port} (layout: attendant/serve/static/foxglove_layout.json)",
            file=sys.stderr,
        )
    if service.access.token is not None and args.token is None:
        print(f"control token: {service.access.token}", file=sys.stderr)
    _logging()
    try:
        service.run_foreground()
    except KeyboardInterrupt:
        pass
    finally:
        service.close()
    return 0


def _add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="scenario2", help="scenario file or shipped name (default scenario2)")
    parser.add_argument("--seconds", type=float, default=8.0, help="wall time of each timed window (s, default 8)")
    parser.add_argument("--stops", type=int, default=8, help="software stops timed per speed (default 8)")
    parser.add_argument("--seed", type=seed, default=0, help="the first trial's seed (default 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument(
        "--ros2",
        action="store_true",
        help="time the software stop beside the ROS 2 node instead: the simulator node in a subprocess, the stop "
        "heard on cmd_vel over DDS (the ros2 extra)",
    )
    parser.add_argument(
        "--domain-id", type=int, default=None, help="with --ros2: the DDS domain (default: a random one in 100-199)"
    )


def _run_bench(args: argparse.Namespace) -> int:
    _need_extra()
    from attendant.serve.bench import run_bench
    from attendant.world.scenario import load_scenario, resolve_scenario

    if not 0.5 <= args.seconds <= 600.0 or args.stops < 1:
        raise AttendantError("--seconds must be in [0.5, 600] and --stops >= 1")
    scenario = load_scenario(resolve_scenario(args.scenario))
    if args.ros2:
        return _run_bench_ros2(args, scenario)
    print(f"timing the served loop on {scenario.name} ...", file=sys.stderr)
    result = run_bench(scenario, args.seconds, args.stops, args.seed, lambda m: print(f"  {m}", file=sys.stderr))
    emit(jsonable(result), args.json)
    return 0


def _run_bench_ros2(args: argparse.Namespace, scenario: Any) -> int:
    import random

    from attendant.commands.ros2_support import require_cyclonedds

    require_cyclonedds()
    from attendant.io.ros2.node import MAX_DOMAIN_ID
    from attendant.serve.bench_ros2 import run_ros2_bench

    domain = args.domain_id if args.domain_id is not None else random.randint(100, 199)
    if not 0 <= domain <= MAX_DOMAIN_ID:
        raise AttendantError(f"--domain-id must be in 0-{MAX_DOMAIN_ID}, got {domain}")
    print(f"timing the software stop beside the ROS 2 node on {scenario.name}, domain {domain} ...", file=sys.stderr)
    result = run_ros2_bench(scenario, args.stops, domain, lambda m: print(f"  {m}", file=sys.stderr))
    emit(jsonable(result), args.json)
    return 0


COMMANDS = [
    Command(
        path=("serve",),
        help="serve the operator page, the robot's screen, a REST API and a Foxglove live view over a simulated trial "
        "(or, with --ros2, beside the attendant's ROS 2 node)",
        add_arguments=_add_serve_arguments,
        run=_run_serve,
    ),
    Command(
        path=("bench", "serve"),
        help="time the served loop: page update rate, real-time factor, software-stop latency, Foxglove channel rates "
        "(--ros2: the software stop beside the ROS 2 node, over DDS)",
        add_arguments=_add_bench_arguments,
        run=_run_bench,
    ),
]
