"""The ``attendant`` command line.

Commands live in :mod:`attendant.commands`: each module there lists
:class:`~attendant.commands.common.Command` objects whose ``path`` places them in the tree (``("bench", "sim")``
is ``attendant bench sim``). User errors (:class:`~attendant.errors.AttendantError`)
and the operating system's refusals (``OSError``: an ``--out`` on a read-only file
system, a full disk) print one line to stderr naming the path and exit with status 2;
there is no traceback for them.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from attendant import __version__
from attendant.commands.common import Command
from attendant.errors import AttendantError, os_error_text


def discover_commands() -> list[Command]:
    """Every ``COMMANDS`` entry of the modules in :mod:`attendant.commands`, sorted by path."""
    import attendant.commands as package

    found: list[Command] = []
    for info in pkgutil.iter_modules(package.__path__):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        found.extend(getattr(module, "COMMANDS", []))
    return sorted(found, key=lambda c: c.path)


def build_parser(commands: Sequence[Command]) -> argparse.ArgumentParser:
    """The argument parser for ``commands`` (groups such as ``bench`` are made on demand)."""
    parser = argparse.ArgumentParser(
        prog="attendant",
        description="A robotic attendant that follows one person and adapts to what they do.",
    )
    parser.add_argument("--version", action="version", version=f"attendant {__version__}")
    groups: dict[tuple[str, ...], argparse._SubParsersAction[argparse.ArgumentParser]] = {}
    parsers: dict[tuple[str, ...], argparse.ArgumentParser] = {(): parser}

    def subparsers_of(prefix: tuple[str, ...]) -> argparse._SubParsersAction[argparse.ArgumentParser]:
        if prefix not in groups:
            groups[prefix] = parsers[prefix].add_subparsers(title="commands", metavar="COMMAND")
        return groups[prefix]

    children: dict[tuple[str, ...], list[str]] = {}
    for command in commands:
        for depth in range(1, len(command.path)):
            names = children.setdefault(command.path[:depth], [])
            if command.path[depth] not in names:
                names.append(command.path[depth])
    for command in commands:
        for depth in range(1, len(command.path)):
            prefix = command.path[:depth]
            if prefix not in parsers:
                listed = ", ".join(children[prefix])
                group = subparsers_of(prefix[:-1]).add_parser(prefix[-1], help=f"{prefix[-1]}: {listed}")
                group.set_defaults(_group=group)
                parsers[prefix] = group
        sub = subparsers_of(command.path[:-1]).add_parser(command.path[-1], help=command.help, description=command.help)
        command.add_arguments(sub)
        sub.set_defaults(_run=command.run)
        parsers[command.path] = sub
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``attendant`` console script; returns the exit status."""
    parser = build_parser(discover_commands())
    args = parser.parse_args(argv)
    run = getattr(args, "_run", None)
    if run is None:
        group = getattr(args, "_group", parser)
        group.print_help()
        return 2
    try:
        return int(run(args))
    except AttendantError as exc:
        print(f"attendant: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"attendant: error: {os_error_text(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("attendant: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
