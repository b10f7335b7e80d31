"""What every command module shares: the :class:`Command` record and ``argparse`` types.

Command modules import this, never :mod:`attendant.cli` (which imports them).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Command:
    """One command: where it sits, its help, how it adds its arguments and how it runs.

    ``run`` returns the process exit status.
    """

    path: tuple[str, ...]
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _int_at_least(text: str, minimum: int, kind: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a {kind} integer, got {text}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"expected a {kind} integer, got {value}")
    return value


def seed(text: str) -> int:
    """An ``argparse`` type for seeds: a non-negative integer (numpy's generators take no other)."""
    return _int_at_least(text, 0, "non-negative")


def positive_int(text: str) -> int:
    """An ``argparse`` type for counts such as ``--jobs``: an integer of at least 1."""
    return _int_at_least(text, 1, "positive")


def emit(result: Mapping[str, Any], as_json: bool) -> None:
    """Print a command's result: one JSON object on stdout, or one ``key: value`` line per entry."""
    if as_json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")
