"""Configuration of the kinodynamic planner (:class:`PlannerConfig`): limits, search and refinement parameters.

All lengths in metres, times in seconds, speeds in m/s and accelerations in m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from attendant.navigation.arrival_field import ArrivalFieldConfig


@dataclass(frozen=True)
class PlannerConfig:
    """Parameters of :class:`~attendant.navigation.planner.KinodynamicPlanner` (SI units).

    Attributes:
        max_speed_mps: speed limit |v| (m/s).
        max_accel_mps2: acceleration limit |a| (m/s^2).
        brake_fraction: share of ``max_accel_mps2`` used for planned braking.
        robot_radius_m: footprint radius (m).
        map_margin_m: extra clearance to the map kept by plans (m).
        person_margin_m: extra gap to predicted people (m).
        prediction_horizon_s: how far ahead walking people's constant-velocity predictions are
            used (s); standing people are avoided at all times.
        safe_clearance_m: clearance from which the field runs at full speed (m).
        min_speed_fraction: field speed fraction at the inflated boundary.
        control_duration_s: how long each control of the tree is held (s).
        integration_step_s: integration and collision-check step (s); also the
            trajectory's sample spacing.
        num_random_controls: random controls tried per expansion besides the
            descent, arrival and stop controls.
        angle_noise_rad: standard deviation of the random controls' direction about the descent (rad).
        heuristic_weight: ``w`` in ``f = t + w * T``.
        exploration_probability: chance an expansion explores towards a sample.
        promising_slack: samples come from cells with ``T <= slack * T(start) + 1 s``.
        max_expansions: search budget (expansions) for a cold plan.
        warm_expansions: search budget when the warm-started plan is valid.
        goal_tolerance_m: the goal is reached within this distance (m) ...
        goal_speed_mps: ... at a speed below this (m/s).
        visited_cell_m: spatial size of the duplicate-pruning cells (m).
        visited_time_s: temporal size of the duplicate-pruning cells (s).
        lookahead_m: pure-pursuit lookahead of the refinement (m).
        connect_radius_m: new nodes this close to the goal try to finish with a braking arrival (m).
        connect_time_s: longest such arrival (s).
        warm_start_hysteresis: keep the warm plan unless the new one is this much faster (fraction).
        field_reuse_m: the arrival-time field is reused while the goal moves less than this (m).
        static_person_speed_mps: people slower than this are drawn into the field as obstacles (m/s).
        reuse_position_tolerance_m: the previous trajectory's tail is reused when the robot is this
            close to it (m) ...
        reuse_blend_s: ... blending the offset away over this time (s).
        pull_iterations: string-pulling passes over the shortcut polyline in the refinement.
        refine_time_slack: the refined trajectory replaces the tree's when it is shorter and at
            most this fraction slower.
        fmm_order: fast-marching order (1 or 2).
        field_cell_factor: the field's cells span this many map cells a side.
    """

    max_speed_mps: float = 1.0
    max_accel_mps2: float = 1.0
    brake_fraction: float = 0.8
    robot_radius_m: float = 0.30
    map_margin_m: float = 0.10
    person_margin_m: float = 0.15
    prediction_horizon_s: float = 8.0
    safe_clearance_m: float = 0.80
    min_speed_fraction: float = 0.15
    control_duration_s: float = 0.8
    integration_step_s: float = 0.1
    num_random_controls: int = 5
    angle_noise_rad: float = 0.8
    heuristic_weight: float = 1.3
    exploration_probability: float = 0.15
    promising_slack: float = 1.6
    max_expansions: int = 400
    warm_expansions: int = 8
    goal_tolerance_m: float = 0.10
    goal_speed_mps: float = 0.15
    visited_cell_m: float = 0.25
    visited_time_s: float = 1.0
    lookahead_m: float = 0.5
    connect_radius_m: float = 3.0
    connect_time_s: float = 5.0
    warm_start_hysteresis: float = 0.05
    field_reuse_m: float = 0.10
    static_person_speed_mps: float = 0.2
    reuse_position_tolerance_m: float = 0.15
    reuse_blend_s: float = 1.0
    pull_iterations: int = 3
    refine_time_slack: float = 0.10
    fmm_order: int = 2
    field_cell_factor: int = 2

    def __post_init__(self) -> None:
        positive = (
            "max_speed_mps",
            "max_accel_mps2",
            "brake_fraction",
            "control_duration_s",
            "integration_step_s",
            "heuristic_weight",
            "promising_slack",
            "goal_tolerance_m",
            "goal_speed_mps",
            "visited_cell_m",
            "visited_time_s",
            "lookahead_m",
            "connect_radius_m",
            "connect_time_s",
        )
        for name in positive:
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive and finite, got {value}")
        if not self.prediction_horizon_s > 0:
            raise ValueError(f"prediction_horizon_s must be positive (inf allowed), got {self.prediction_horizon_s}")
        for name in (
            "robot_radius_m",
            "map_margin_m",
            "person_margin_m",
            "warm_start_hysteresis",
            "field_reuse_m",
            "static_person_speed_mps",
            "reuse_position_tolerance_m",
            "reuse_blend_s",
            "refine_time_slack",
        ):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.brake_fraction > 1:
            raise ValueError(f"brake_fraction must be <= 1, got {self.brake_fraction}")
        if not 0 <= self.exploration_probability <= 1:
            raise ValueError(f"exploration_probability must be in [0, 1], got {self.exploration_probability}")
        if self.control_duration_s < self.integration_step_s:
            raise ValueError("control_duration_s must be at least integration_step_s")
        if self.max_expansions < 1 or min(self.warm_expansions, self.num_random_controls, self.pull_iterations) < 0:
            raise ValueError("max_expansions must be >= 1, warm_expansions and num_random_controls >= 0")

    def field_config(self) -> ArrivalFieldConfig:
        """The arrival-time field's configuration matching these limits."""
        return ArrivalFieldConfig(
            max_speed_mps=self.max_speed_mps,
            robot_radius_m=self.robot_radius_m,
            safe_clearance_m=max(self.safe_clearance_m, self.robot_radius_m + 1e-3),
            min_speed_fraction=self.min_speed_fraction,
            fmm_order=self.fmm_order,
            cell_factor=self.field_cell_factor,
        )

    @property
    def brake_mps2(self) -> float:
        """Deceleration used for planned stops (m/s^2)."""
        return self.brake_fraction * self.max_accel_mps2
