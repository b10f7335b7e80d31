"""Where tracks may start: not on static structure (walls, furniture).

Two sources of static structure, both behind the :class:`BirthFilter` protocol that
:class:`~attendant.tracking.tracker.PeopleTracker` consults before starting a track:

- :class:`MapBirthFilter`: a given occupancy grid and the registered seats (fixed
  frame); no track starts where ``grid.clearance_m < clearance_m`` or at a seat's leg,
  and detections on occupied cells or seat legs are dropped.
- :class:`OnlineStaticMap`: learnt from the scans themselves, in the fixed (odometry)
  frame. Every scan point adds one hit to its cell; hits decay with time constant
  ``decay_time_s`` (lazily, per cell). A cell whose decayed hit count exceeds
  ``static_hits`` has been seen occupied for a few seconds on end: static structure.
  A walking person's legs occupy a cell for a fraction of a second; a person who
  stands still is already tracked (the filter only stops new tracks). It needs a
  fixed frame: on a moving robot without odometry it must not be used.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, Pose2D
from attendant.validation import require_positive
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

BoolArray = NDArray[np.bool_]


class BirthFilter(Protocol):
    """Decides where new tracks may start, and which detections are static structure."""

    def allows(self, xy_m: FloatArray, stamp_s: float) -> BoolArray:
        """For fixed-frame points ``(N, 2)`` at ``stamp_s``: may a track start there? ``(N,)``."""
        ...

    def suppresses(self, xy_m: FloatArray, stamp_s: float) -> BoolArray:
        """For fixed-frame detections ``(N, 2)``: are they known static structure (dropped)? ``(N,)``."""
        ...


class MapBirthFilter:
    """A given map (fixed frame): walls and registered furniture.

    No track starts within ``clearance_m`` of a blocked cell of ``grid`` (points off the
    grid are allowed) or within ``seat_leg_radius_m`` of a seat's leg. Detections on a
    blocked cell or on a seat's leg are dropped: a person's legs cannot be there (a
    seated person's legs are in front of the seat, not at its legs).
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        clearance_m: float = 0.15,
        seats: Sequence[Seat] = (),
        seat_leg_radius_m: float = 0.15,
    ) -> None:
        if not (clearance_m >= 0.0 and seat_leg_radius_m >= 0.0):
            raise ValueError("need clearance_m >= 0 and seat_leg_radius_m >= 0")
        self.grid = grid
        self.clearance_m = clearance_m
        self.seat_leg_radius_m = seat_leg_radius_m
        legs = [s.leg_centres_xy() for s in seats]
        self._seat_legs = np.concatenate(legs) if legs else np.zeros((0, 2))

    def _near_seat_leg(self, xy_m: FloatArray) -> BoolArray:
        if self._seat_legs.shape[0] == 0 or xy_m.shape[0] == 0:
            return np.zeros(xy_m.shape[0], dtype=bool)
        d = np.hypot(xy_m[:, None, 0] - self._seat_legs[None, :, 0], xy_m[:, None, 1] - self._seat_legs[None, :, 1])
        return np.asarray(d.min(axis=1) <= self.seat_leg_radius_m)

    def allows(self, xy_m: FloatArray, stamp_s: float) -> BoolArray:
        """See :meth:`BirthFilter.allows` (the map is static: ``stamp_s`` is not used)."""
        on_map = self.grid.inside(xy_m)
        near_wall = on_map & (self.grid.clearance_m(xy_m) < self.clearance_m)
        return np.asarray(~near_wall & ~self._near_seat_leg(xy_m))

    def suppresses(self, xy_m: FloatArray, stamp_s: float) -> BoolArray:
        """See :meth:`BirthFilter.suppresses`."""
        on_map = self.grid.inside(xy_m)
        blocked = np.zeros(xy_m.shape[0], dtype=bool)
        if on_map.any():
            cells = self.grid.world_to_cell(xy_m[on_map])
            blocked[on_map] = self.grid.occupied[cells[:, 1], cells[:, 0]]
        return np.asarray(blocked | self._near_seat_leg(xy_m))


@dataclass(frozen=True)
class OnlineStaticMapConfig:
    """Parameters of :class:`OnlineStaticMap`.

    Attributes:
        resolution_m: cell size; size_m: edge of the square map centred on the first pose.
        decay_time_s: time constant of the hit decay.
        static_hits: decayed hits above which a cell is static (about this many scans in a row).
        neighbourhood_cells: a start is refused if any cell within this many cells is static.
    """

    resolution_m: float = 0.1
    size_m: float = 120.0
    decay_time_s: float = 4.0
    static_hits: float = 8.0
    neighbourhood_cells: int = 1

    def __post_init__(self) -> None:
        require_positive(self, "resolution_m", "size_m", "decay_time_s", "static_hits")
        if self.neighbourhood_cells < 0:
            raise ValueError("neighbourhood_cells must be >= 0")


class OnlineStaticMap:
    """Static structure learnt from scan points in a fixed frame (see the module docstring)."""

    def __init__(self, config: OnlineStaticMapConfig | None = None) -> None:
        self.config = config if config is not None else OnlineStaticMapConfig()
        n = math.ceil(self.config.size_m / self.config.resolution_m)
        self._n = n
        self._hits = np.zeros((n, n), dtype=np.float64)
        self._stamp = np.zeros((n, n), dtype=np.float64)
        self._origin: tuple[float, float] | None = None

    def _cells(self, xy_m: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64], BoolArray]:
        assert self._origin is not None
        res = self.config.resolution_m
        ix = np.floor((xy_m[:, 0] - self._origin[0]) / res).astype(np.int64)
        iy = np.floor((xy_m[:, 1] - self._origin[1]) / res).astype(np.int64)
        ok = (ix >= 0) & (ix < self._n) & (iy >= 0) & (iy < self._n)
        return ix, iy, ok

    def observe(self, points_xy_m: FloatArray, sensor_pose: Pose2D, stamp_s: float) -> None:
        """Add one scan: its points ``(M, 2)`` in the sensor frame, the sensor's fixed-frame pose."""
        if self._origin is None:
            half = 0.5 * self.config.size_m
            self._origin = (sensor_pose.x_m - half, sensor_pose.y_m - half)
        pts = sensor_pose.transform_points(points_xy_m)
        pts = pts[np.isfinite(pts).all(axis=1)]
        ix, iy, ok = self._cells(pts)
        # One hit per cell and scan.
        flat = np.unique(iy[ok] * self._n + ix[ok])
        r, c = np.divmod(flat, self._n)
        decay = np.exp(-np.maximum(stamp_s - self._stamp[r, c], 0.0) / self.config.decay_time_s)
        self._hits[r, c] = self._hits[r, c] * decay + 1.0
        self._stamp[r, c] = stamp_s

    def static_level(self, xy_m: FloatArray, stamp_s: float) -> FloatArray:
        """Highest decayed hit count ``(N,)`` around each fixed-frame point ``(N, 2)`` at ``stamp_s``."""
        out = np.zeros(xy_m.shape[0])
        if self._origin is None or xy_m.shape[0] == 0:
            return out
        ix, iy, ok = self._cells(xy_m)
        k = self.config.neighbourhood_cells
        for dy in range(-k, k + 1):
            for dx in range(-k, k + 1):
                jx = np.clip(ix + dx, 0, self._n - 1)
                jy = np.clip(iy + dy, 0, self._n - 1)
                decay = np.exp(-np.maximum(stamp_s - self._stamp[jy, jx], 0.0) / self.config.decay_time_s)
                out = np.maximum(out, np.where(ok, self._hits[jy, jx] * decay, 0.0))
        return out

    def allows(self, xy_m: FloatArray, stamp_s: float) -> BoolArray:
        """May a track start at each fixed-frame point ``(N, 2)`` at ``stamp_s``? ``(N,)``."""
        return np.asarray(self.static_level(xy_m, stamp_s) <= self.config.static_hits)

    def suppresses(self, xy_m: FloatArray, stamp_s: float) -> BoolArray:
        """Nothing: a learnt static cell may be a person standing still, whose track goes on."""
        return np.zeros(xy_m.shape[0], dtype=bool)
