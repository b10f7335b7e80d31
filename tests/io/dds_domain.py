"""DDS domains for the tests: disjoint between pytest-xdist workers, new for each test of a worker.

Two tests on one domain at the same time hear each other's samples; the workers of
``pytest -n N`` run tests at the same time, so each worker draws from its own block.
"""

from __future__ import annotations

import itertools
import os
import re

_BLOCK = 30
"""Domains per worker: workers gw0-gw3 get 100-129, 130-159, 160-189, 190-219 (more workers share blocks)."""

_counter = itertools.count()


def free_domain() -> int:
    """A DDS domain id no other worker uses, different for each call in this process (cycling)."""
    match = re.fullmatch(r"gw(\d+)", os.environ.get("PYTEST_XDIST_WORKER", "gw0"))
    worker = int(match.group(1)) if match else 0
    return 100 + _BLOCK * (worker % 4) + next(_counter) % _BLOCK
