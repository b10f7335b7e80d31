"""Building the attendant node's stack off the node's thread, so that the node keeps answering frames.

Building the default stack for a map loads the models and precomputes the localiser's
likelihood field and the navigation grid: 0.4 s on a quiet 2-core host, 3 s on a loaded
one. Done in the map's callback, that stopped the node's single thread for as long: no
frame was answered, no stop repeated, and the simulator's people walked on. A
:class:`StackBuilder` runs the factory in one background thread per request; the node
polls it between frames (:meth:`StackBuilder.poll`) and installs the newest stack.
Requests made while a build runs are merged: only the last one is built next.
:class:`StackSlot` holds the node's stack: what it was built for, and the initial pose
handed to each new one.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from attendant.io.ros2.attendant_node_config import AttendantRunSummary
from attendant.io.ros2.attendant_stack import node_stack
from attendant.io.ros2.stack import Localizing, Stack, StackFactory
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

LOG = logging.getLogger("attendant.ros2.attendant")


@dataclass(frozen=True)
class BuildRequest:
    """What to build a stack for: the map and the registered seats."""

    grid: OccupancyGrid
    seats: tuple[Seat, ...]


@dataclass(frozen=True)
class Built:
    """A finished build: the stack (None if the factory raised, then ``error`` says what).

    ``seconds``: wall time from the first request of this build (a request superseded while
    it was built included) to the build's end.
    """

    request: BuildRequest
    stack: Stack | None
    seconds: float
    error: str | None = None


class StackBuilder:
    """Runs a :class:`~attendant.io.ros2.stack.StackFactory` in a background thread, one build at a time."""

    def __init__(self, factory: StackFactory, config_path: Path | None) -> None:
        self._factory = factory
        self._config_path = config_path
        self._lock = threading.Lock()
        self._running: BuildRequest | None = None
        self._next: BuildRequest | None = None
        self._done: Built | None = None
        self._requested_s = 0.0

    def build_now(self, grid: OccupancyGrid, seats: Sequence[Seat]) -> Stack:
        """Build in the caller's thread (raises what the factory raises)."""
        return node_stack(self._factory(grid, tuple(seats), self._config_path))

    def request(self, grid: OccupancyGrid, seats: Sequence[Seat]) -> None:
        """Build a stack for ``grid`` and ``seats`` in the background (after the build running now, if any)."""
        req = BuildRequest(grid, tuple(seats))
        with self._lock:
            if self._running is None and self._next is None:
                self._requested_s = time.monotonic()
            if self._running is not None:
                self._next = req
                return
            self._start(req)

    @property
    def building(self) -> bool:
        """Whether a build runs or waits."""
        with self._lock:
            return self._running is not None or self._next is not None

    def building_for_s(self) -> float:
        """For how long (wall s) the stack has been waited for since the first request (0 when no build runs)."""
        with self._lock:
            return time.monotonic() - self._requested_s if self._running is not None else 0.0

    def poll(self) -> Built | None:
        """The build finished since the last call, if any (a build superseded by a newer request is dropped)."""
        with self._lock:
            done, self._done = self._done, None
            return done

    def _start(self, req: BuildRequest) -> None:
        """Start building ``req`` (with ``_lock`` held)."""
        self._running = req
        threading.Thread(target=self._run, args=(req,), name="attendant-stack-build", daemon=True).start()

    def _run(self, req: BuildRequest) -> None:
        stack: Stack | None = None
        error: str | None = None
        try:
            stack = self.build_now(req.grid, req.seats)
        except Exception as exc:  # the factory is the user's code: report it, the node stays up and stopped
            LOG.exception("building the stack failed")
            error = f"{type(exc).__name__}: {exc}"
        with self._lock:
            self._running = None
            if self._next is None:
                self._done = Built(req, stack, time.monotonic() - self._requested_s, error)
            else:  # superseded by a newer request: build that one instead
                nxt, self._next = self._next, None
                self._start(nxt)


class StackSlot:
    """The node's stack: built for the newest map and seats, localisation restarted at the initial pose.

    Builds run in the background (:class:`StackBuilder`) except :meth:`set_map`; call
    :meth:`poll` between frames to install a finished one. ``summary`` is updated with the
    builds (``stack_builds``, ``stack_build_s``, ``seats``).
    """

    def __init__(
        self,
        factory: StackFactory,
        config_path: Path | None,
        seats: Sequence[Seat],
        summary: AttendantRunSummary,
        initial_pose: Pose2D | None,
        seats_topic: str,
    ) -> None:
        self.builder = StackBuilder(factory, config_path)
        self.stack: Stack | None = None
        self.grid: OccupancyGrid | None = None
        """The map of the stack running or being built."""
        self.seats = tuple(seats)
        self.summary = summary
        self.initial: tuple[Pose2D, float | None, float | None] | None = None
        """The initial pose and its spreads (m, rad; None: the localiser's defaults)."""
        if initial_pose is not None:
            self.initial = (initial_pose, None, None)
        self._seats_topic = seats_topic

    def want_map(self, grid: OccupancyGrid) -> bool:
        """Build for ``grid`` unless it is the map already built or being built; True if a build started."""
        if self.grid is not None and same_grid(grid, self.grid):
            return False
        self.grid = grid
        self.builder.request(grid, self.seats)
        return True

    def want_seats(self, seats: Sequence[Seat]) -> bool:
        """Rebuild with ``seats`` if they are new and there is a map; True if they were new."""
        if tuple(seats) == self.seats:
            return False
        self.seats = tuple(seats)
        if self.grid is not None:
            self.builder.request(self.grid, self.seats)
        return True

    def restart(self) -> None:
        """Drop the stack and build a fresh one for the same map and seats."""
        self.stack = None
        if self.grid is not None:
            self.builder.request(self.grid, self.seats)

    def set_map(self, grid: OccupancyGrid) -> None:
        """Build the stack for ``grid`` now, in this thread."""
        self.grid = grid
        t0 = time.monotonic()
        self._install(self.builder.build_now(grid, self.seats), grid, self.seats, time.monotonic() - t0)

    def poll(self) -> str | None:
        """Install the stack a finished build made; returns the build's error if the factory raised."""
        built = self.builder.poll()
        if built is None:
            return None
        if built.stack is None:
            return built.error
        self._install(built.stack, built.request.grid, built.request.seats, built.seconds)
        return None

    def set_initial(self, pose: Pose2D, std_xy_m: float | None, std_yaw_rad: float | None) -> None:
        """Restart localisation around ``pose`` now, and again whenever a new stack is installed."""
        self.initial = (pose, std_xy_m, std_yaw_rad)
        self._relocalize()

    def _install(self, stack: Stack, grid: OccupancyGrid, seats: Sequence[Seat], seconds: float) -> None:
        replacing = self.stack is not None
        self.stack = stack
        s = self.summary
        s.stack_builds, s.stack_build_s, s.seats = s.stack_builds + 1, seconds, len(seats)
        LOG.info(
            "%s stack for a %dx%d map at %.3f m/cell with %d seats in %.2f s",
            "rebuilt the" if replacing else "built the",
            grid.width,
            grid.height,
            grid.resolution_m,
            len(seats),
            seconds,
        )
        if not seats:
            LOG.warning(
                "no registered seats (none on /%s, none given): the target's sitting down cannot be "
                "recognised, the robot only follows",
                self._seats_topic,
            )
        self._relocalize()

    def _relocalize(self) -> None:
        if self.initial is None or self.stack is None:
            return
        pose, std_xy, std_yaw = self.initial
        if not isinstance(self.stack, Localizing):
            LOG.warning("the stack does not localise itself: initial pose %s ignored", pose)
            return
        try:
            self.stack.relocalize(pose, std_xy, std_yaw)
        except ValueError as exc:
            LOG.warning("initial pose %s not taken: %s", pose, exc)
            return
        LOG.info("localisation restarted at x=%.3f m, y=%.3f m, yaw=%.3f rad", pose.x_m, pose.y_m, pose.yaw_rad)


def same_grid(a: OccupancyGrid, b: OccupancyGrid) -> bool:
    """Whether two grids are the same map (resolution compared at float32 precision, as on the wire)."""
    return (
        a.data.shape == b.data.shape
        and math.isclose(a.resolution_m, b.resolution_m, rel_tol=1e-6)
        and math.isclose(a.origin.x_m, b.origin.x_m, abs_tol=1e-9)
        and math.isclose(a.origin.y_m, b.origin.y_m, abs_tol=1e-9)
        and bool(np.array_equal(a.data, b.data))
    )
