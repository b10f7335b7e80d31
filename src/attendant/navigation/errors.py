"""Typed failures of the navigation stage.

Every error derives from :class:`NavigationError` (an
:class:`~attendant.errors.AttendantError`), so the command line prints it as a user
error. A control loop catches :class:`PlanningError` and holds the robot still
(see :class:`~attendant.navigation.navigator.Navigator`).
"""

from __future__ import annotations

from attendant.errors import AttendantError


class NavigationError(AttendantError):
    """Base class of the navigation stage's errors."""


class LocalizationError(NavigationError):
    """The localiser cannot use its input."""


class UnknownMountError(LocalizationError):
    """A scan came from a scanner whose pose on the robot is not known."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        super().__init__(
            f"scan from frame '{frame_id}' has no mount and none is configured; cannot place its beams on the robot"
        )


class PlanningError(NavigationError):
    """The planner returned no trajectory; the robot must hold still."""


class EmptyMapError(PlanningError):
    """The map has no free cell to plan in."""


class GoalOffMap(PlanningError):
    """The goal lies outside the map."""


class GoalInCollision(PlanningError):
    """The goal is inside an obstacle, or closer to one than the robot's radius."""


class GoalEnclosed(PlanningError):
    """The goal is free but walled in: no free cell next to it to march the arrival times from."""


class StartInCollision(PlanningError):
    """The robot's current position is inside an obstacle or a (predicted) person."""


class NoPathFound(PlanningError):
    """The search budget ran out without reaching the goal."""
