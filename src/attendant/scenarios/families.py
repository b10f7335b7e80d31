"""The registry of scenario families: name, one line of description, draw, and the seed range of each split.

Every family has the same fixed, disjoint seed ranges per split (:data:`SPLITS`): training
and tuning use ``train`` and ``validation`` seeds, results are reported on ``test`` seeds.
A family's draw for a seed is independent of every other family's (the family's name is
hashed into the generator's seed).
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from attendant.errors import AttendantError
from attendant.scenarios import crowd, draws, hesitate, waiting_room
from attendant.scenarios.checks import Draft


class ScenarioGenerationError(AttendantError):
    """A family, split or seed that does not exist, or a family that cannot satisfy its own rules."""


@dataclass(frozen=True)
class SeedRange:
    """Seeds ``first`` to ``last`` inclusive."""

    first: int
    last: int

    def __contains__(self, seed: object) -> bool:
        return isinstance(seed, int) and self.first <= seed <= self.last

    def __str__(self) -> str:
        return f"{self.first}-{self.last}"


SPLITS: dict[str, SeedRange] = {
    "train": SeedRange(0, 9999),
    "validation": SeedRange(10000, 10999),
    "test": SeedRange(20000, 20999),
}
"""The seed range of each split, the same for every family; disjoint."""


@dataclass(frozen=True)
class Family:
    """A family of scenarios: its name, one line saying what it tests, and its draw."""

    name: str
    description: str
    draw: Callable[[np.random.Generator], Draft]

    @property
    def key(self) -> int:
        """A stable number of the family's name, mixed into every seed it draws from."""
        return zlib.crc32(self.name.encode())

    def rng(self, seed: int, attempt: int) -> np.random.Generator:
        """The generator of ``seed``'s ``attempt``-th draw (attempts after an invalid draw use the next)."""
        return np.random.default_rng([self.key, seed, attempt])


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "open_room",
            "free-standing chairs or a row in a room up to 15 m x 15 m with clutter, or through a doorway; any approach side",
            draws.open_room,
        ),
        Family(
            "turn_back",
            "corridor: the target walks on, turns back past the robot, goes on or sits behind it",
            draws.turn_back,
        ),
        Family(
            "stand_up", "the target sits, stands up after 5-60 s, walks on and sits on another seat", draws.stand_up
        ),
        Family(
            "crowd",
            "corridor or hall with 3-8 others walking the other way or across (some on real ETH/UCY paths), groups of 2-3",
            crowd.crowd,
        ),
        Family(
            "bench",
            "a bench against a wall with 1-2 bystanders sitting or standing; the target sits at an end or the middle",
            draws.bench_family,
        ),
        Family(
            "pass_by",
            "the target walks past seats without sitting: slowing, passing 0.3-0.5 m away, or stopping beside one",
            draws.pass_by,
        ),
        Family(
            "cramped", "a chair in a corner or a niche of a narrow corridor (1.8-2.5 m) with L-turns", draws.cramped
        ),
        Family(
            "hesitate",
            "a hall with 2-4 seats: the target stops, slows and turns at seats, then sits (after a stop, rising again) or leaves",
            hesitate.hesitate,
        ),
        Family(
            "waiting_room",
            "rows of 3-6 chairs behind a doorway, some taken; the target walks in and sits on a free chair",
            waiting_room.waiting_room,
        ),
    )
}
"""Every family by name."""


def family(name: str) -> Family:
    """The family ``name``; :class:`ScenarioGenerationError` listing the known ones otherwise."""
    if name not in FAMILIES:
        raise ScenarioGenerationError(f"unknown scenario family {name!r} (known: {', '.join(FAMILIES)})")
    return FAMILIES[name]


def split_range(split: str) -> SeedRange:
    """The seed range of ``split``; :class:`ScenarioGenerationError` naming the splits otherwise."""
    if split not in SPLITS:
        raise ScenarioGenerationError(f"unknown split {split!r} (known: {', '.join(SPLITS)})")
    return SPLITS[split]


def seeds(split: str, first: int | None, count: int) -> range:
    """``count`` seeds of ``split`` from ``first`` (None: the split's first); refused if any lies outside it."""
    r = split_range(split)
    start = r.first if first is None else first
    if count < 1:
        raise ScenarioGenerationError(f"count must be at least 1, got {count}")
    if start not in r or start + count - 1 not in r:
        raise ScenarioGenerationError(
            f"seeds {start}-{start + count - 1} are not all in the {split} split ({r}); "
            f"at most {r.last - r.first + 1} seeds from {r.first}"
        )
    return range(start, start + count)
