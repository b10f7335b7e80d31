"""DDS domains for the tests: disjoint between pytest-xdist workers, new for each test of a worker.

Two tests on one domain at the same time hear each other's samples; the workers of
``pytest -n N`` run tests at the same time, so each worker draws from its own block.
"""

from __future__ import annotations

import itertools
import os
import re

_FIRST = 20
"""The lowest domain used (0, a robot's default, and its neighbours stay free)."""
_BLOCK = 26
_WORKERS = 8
"""Domains per worker and blocks: workers gw0-gw7 get 20-45, 46-71, ..., 202-227 (domain ids end at 232);
a hand run with ``PYTEST_XDIST_WORKER=gw5`` beside ``pytest -n 2`` does not share their domains."""

_counter = itertools.count()


def free_domain() -> int:
    """A DDS domain id no other worker uses, different for each call in this process (cycling)."""
    match = re.fullmatch(r"gw(\d+)", os.environ.get("PYTEST_XDIST_WORKER", "gw0"))
    worker = int(match.group(1)) if match else 0
    return _FIRST + _BLOCK * (worker % _WORKERS) + next(_counter) % _BLOCK
