"""Navigation: Monte Carlo localisation, arrival-time field, kinodynamic planner, controller.

- :class:`MonteCarloLocalizer` (``localization``): pose and covariance on the given map;
  its configuration, sensor model, motion model, resampling and recovery in ``mcl_config``,
  ``mcl_likelihood``, ``mcl_motion``, ``mcl_resampling`` and ``mcl_recovery``, the scans'
  end points in ``scan_geometry``.
- :func:`arrival_time_field` (``arrival_field``): fast-marching arrival times to a goal.
- :class:`KinodynamicPlanner` (``planner``): randomized kinodynamic tree guided by the
  field, checked against the map and people predicted in (x, y, t); its configuration,
  node store, tree growth, path refinement and warm starts in ``planner_config``,
  ``planner_tree``, ``planner_search``, ``planner_refinement`` and ``planner_warm_start``.
- :class:`TrajectoryController` (``controller``): trajectory following with a safety stop.
- :class:`Navigator` (``navigator``): one replan-and-follow cycle that never raises.
"""

from attendant.navigation.arrival_field import ArrivalField, ArrivalFieldConfig, arrival_time_field
from attendant.navigation.collision import CollisionChecker, PredictedPerson
from attendant.navigation.controller import ControllerConfig, ControlOutput, TrajectoryController
from attendant.navigation.errors import (
    EmptyMapError,
    GoalEnclosed,
    GoalInCollision,
    GoalOffMap,
    LocalizationError,
    NavigationError,
    NoPathFound,
    PlanningError,
    StartInCollision,
    UnknownMountError,
)
from attendant.navigation.localization import LocalizationEstimate, MclConfig, MonteCarloLocalizer
from attendant.navigation.navigator import NavigationOutput, Navigator
from attendant.navigation.planner import KinodynamicPlanner, PlannerConfig
from attendant.navigation.trajectory import Trajectory

__all__ = [
    "ArrivalField",
    "ArrivalFieldConfig",
    "CollisionChecker",
    "ControlOutput",
    "ControllerConfig",
    "EmptyMapError",
    "GoalEnclosed",
    "GoalInCollision",
    "GoalOffMap",
    "KinodynamicPlanner",
    "LocalizationError",
    "LocalizationEstimate",
    "MclConfig",
    "MonteCarloLocalizer",
    "NavigationError",
    "NavigationOutput",
    "Navigator",
    "NoPathFound",
    "PlannerConfig",
    "PlanningError",
    "PredictedPerson",
    "StartInCollision",
    "Trajectory",
    "TrajectoryController",
    "UnknownMountError",
    "arrival_time_field",
]
