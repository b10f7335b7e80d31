"""The waiting-position search's parameters and results (Sec. III-C-2).

:class:`WaitingConfig` holds the score parameters of Eq. 1-4 and the search's rules;
:class:`ScoreMaps` the score maps over the searched window; :class:`WaitingPosition` the
outcome of one search. The search itself is
:class:`~attendant.behaviour.waiting_position.WaitingPositionPlanner`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, Pose2D
from attendant.validation import require_non_negative

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class WaitingConfig:
    """Parameters of the waiting-position scores (paper's values where it gives them).

    Attributes:
        goal_distance_m: ``d_g``, preferred distance to the seated person (paper: 0.5 m, the
            touch screen within reach).
        social_distance_m: ``d_sd``, Hall's personal/social boundary (paper: 1.2 m).
        front_left_deg: ``th_FL``, bearing of the front-left approach from the person's front
            (deg, counter-clockwise). Woods et al. (2006) and the related Hertfordshire trials found
            that seated people dislike a frontal approach and prefer one from the front-left or
            front-right (with a slight, not strong, preference for the right); the paper takes both
            diagonals, and +-45 deg, halfway between front and side, is our choice of diagonal.
        front_right_deg: ``th_FR`` (deg), -45 by symmetry.
        s_ob_per_m2: ``s_ob`` (1/m^2); 8 makes ``f_ob`` 0.5 at 0.29 m and 0.9 at 0.54 m from an obstacle.
        s_d_per_m2: ``s_d`` (1/m^2); ln 2 / 0.2^2, so the distance term halves 0.2 m off ``d_g``.
        s_th_per_rad2: ``s_th`` (1/rad^2); ln 2 / (pi/8)^2, so the angle term halves 22.5 deg off
            the preferred bearing and is 1/16 straight in front of or beside the person.
        s_sd_per_m2: ``s_sd`` (1/m^2); 6.4 gives 0.77 at 1.0 m, 0.1 at 0.6 m and 1e-4 at a bystander.
        area_size_m: edge of the square candidate area centred on the target (m).
        robot_radius_m: radius of the robot's footprint: obstacles and seats are inflated by it (m).
        person_radius_m: radius of a person's body, also kept clear of the robot's footprint (m).
        near_tie_rel_tol: candidates within this fraction of the best score are "almost the same
            score" (paper, Sec. III-C-2-d) and compete on path length from the robot.
        strict_social_distance: keep outside every bystander's ``d_sd`` whenever a free, reachable
            candidate there exists (Eq. 3 alone only lowers the score).
        min_score: a candidate outside every bystander's ``d_sd`` counts for
            ``strict_social_distance`` only if its total score reaches this (so a far corner with
            a negligible score does not displace a good spot just inside ``d_sd``).
        require_line_of_sight: candidates must see the target: no occupied map cell on the
            segment between them, so the robot never waits behind a wall.
        reach_margin_m: margin around the candidate area and the robot within which paths are
            searched for reachability and path length (m).
        seed_search_radius_m: when the robot's own cell is not free (it stands within an
            inflated obstacle), paths start from the nearest free cell within this radius (m).
        path_pool_cells: block size (cells) of the fast-marching grid for path lengths, used
            only when ``path_pool_cells * resolution <= robot_radius_m`` (else 1, full resolution).
    """

    goal_distance_m: float = 0.5
    social_distance_m: float = 1.2
    front_left_deg: float = 45.0
    front_right_deg: float = -45.0
    s_ob_per_m2: float = 8.0
    s_d_per_m2: float = math.log(2.0) / 0.2**2
    s_th_per_rad2: float = math.log(2.0) / (math.pi / 8.0) ** 2
    s_sd_per_m2: float = 6.4
    area_size_m: float = 8.0
    robot_radius_m: float = 0.25
    person_radius_m: float = 0.2
    near_tie_rel_tol: float = 0.05
    strict_social_distance: bool = True
    min_score: float = 0.01
    require_line_of_sight: bool = True
    reach_margin_m: float = 1.0
    seed_search_radius_m: float = 0.5
    path_pool_cells: int = 2

    def __post_init__(self) -> None:
        positive = (
            "goal_distance_m",
            "social_distance_m",
            "s_ob_per_m2",
            "s_d_per_m2",
            "s_th_per_rad2",
            "s_sd_per_m2",
            "area_size_m",
            "robot_radius_m",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive and finite, got {value}")
        require_non_negative(self, "person_radius_m", "reach_margin_m", "seed_search_radius_m")
        for name in ("front_left_deg", "front_right_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and -180.0 <= value <= 180.0):
                raise ValueError(f"{name} must be in [-180, 180] deg, got {value}")
        if self.path_pool_cells < 1:
            raise ValueError(f"path_pool_cells must be >= 1, got {self.path_pool_cells}")
        if not 0.0 <= self.min_score < 1.0:
            raise ValueError(f"min_score must be in [0, 1), got {self.min_score}")
        if not 0.0 <= self.near_tie_rel_tol < 1.0:
            raise ValueError(f"near_tie_rel_tol must be in [0, 1), got {self.near_tie_rel_tol}")

    @property
    def position_reach_m(self) -> float:
        """Distance (m) from the target beyond which ``f_pos < 1e-12``: no candidate lies farther."""
        return self.goal_distance_m + math.sqrt(-math.log(1e-12) / self.s_d_per_m2)

    @property
    def obstacle_distance_cap_m(self) -> float:
        """Obstacle distance (m) beyond which ``f_ob`` is within 1e-6 of 1; distances are capped there."""
        return math.sqrt(-math.log(1e-6) / self.s_ob_per_m2)


@dataclass(frozen=True, eq=False)
class ScoreMaps:
    """The score maps over the searched window, for plotting and inspection.

    All arrays have shape ``(H, W)`` indexed ``[iy, ix]`` with ``iy`` growing with ``y``
    (like :class:`~attendant.world.grid.OccupancyGrid`); ``extent_m`` is
    ``(x_min, x_max, y_min, y_max)`` of the window's cell edges (m), ready for
    ``imshow(..., origin="lower", extent=extent_m)``.

    Attributes:
        f_ob: collision safety in ``[0, 1)``.
        f_pos: distance and approach angle to the target in ``[0, 1]`` (0 beyond ``position_reach_m``).
        f_sd: social distance to the others in ``(0, 1]``.
        total: ``f_ob * f_pos * f_sd``, zero outside ``candidates``.
        candidates: free, reachable cells inside the candidate area that the search kept.
        extent_m: window bounds (m).
    """

    f_ob: FloatArray
    f_pos: FloatArray
    f_sd: FloatArray
    total: FloatArray
    candidates: BoolArray
    extent_m: tuple[float, float, float, float]


@dataclass(frozen=True, eq=False)
class WaitingPosition:
    """The outcome of one waiting-position search.

    Attributes:
        pose: where to wait, facing the target; when ``found`` is False, the robot's own pose
            (the fallback: hold position).
        score: total score ``f`` at ``pose`` (0 when not found).
        found: whether a free, reachable candidate was chosen.
        reason: one line saying why this pose was chosen or why the search fell back.
        maps: the score maps (None when the search could not start, e.g. target off the map).
    """

    pose: Pose2D
    score: float
    found: bool
    reason: str
    maps: ScoreMaps | None
