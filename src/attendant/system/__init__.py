"""The closed loop: every stage wired into the attendant (the paper's Fig. 7).

- :mod:`~attendant.system.interfaces`: what each stage must provide (``typing.Protocol``).
- :mod:`~attendant.system.pipeline`: :class:`~attendant.system.pipeline.Attendant`, the
  orchestration of one cycle per sensor frame.
- :mod:`~attendant.system.build`: the default stages wired together
  (:func:`build_attendant`, and :func:`build_stack` for the ROS 2 node).
- :mod:`~attendant.system.stages`: the default stages' adapters to the interfaces.
- :mod:`~attendant.system.motion`, :mod:`~attendant.system.goals`,
  :mod:`~attendant.system.odometry`, :mod:`~attendant.system.seats`,
  :mod:`~attendant.system.rising`: the parts of the cycle between the stages.
- :mod:`~attendant.system.output`, :mod:`~attendant.system.report`,
  :mod:`~attendant.system.timing`: what a cycle hands out.

The builders are imported on first use, so that importing a light module of the package
(:mod:`~attendant.system.output`, for the ROS 2 side) does not load every stage.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from attendant.system.build import build_attendant, build_stack

__all__ = ["build_attendant", "build_stack"]


def __getattr__(name: str) -> object:
    """:func:`build_attendant` and :func:`build_stack`, imported from :mod:`attendant.system.build` on first use."""
    if name in __all__:
        return getattr(importlib.import_module("attendant.system.build"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
