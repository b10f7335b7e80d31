"""A simulated trial recorded as a rosbag2 folder in MCAP, under the ROS 2 nodes' topic names."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from attendant.io.recording import McapRecorder, RunRecorder
from attendant.io.ros2.stack import StackOutput
from attendant.types import LaserScan, Odometry
from attendant.world.scenario import Scenario


class TrialMcap:
    """One trial's recording: the map (latched) first, then every frame; complete after :meth:`close`."""

    def __init__(self, path: Path, scenario: Scenario) -> None:
        self._run = RunRecorder(McapRecorder.open(path, overwrite=True))  # a folder of the report's own
        self._run.map(scenario.grid)

    def frame(self, stamp_s: float, scans: Sequence[LaserScan], odometry: Odometry, output: StackOutput) -> None:
        """Record the frame's scans, odometry and the stack's outputs at ``stamp_s`` (s)."""
        self._run.frame(stamp_s, scans, odometry, output)

    def close(self) -> None:
        """Write the recording's index and metadata."""
        self._run.recorder.close()


def open_trial_recording(path: Path, scenario: Scenario) -> TrialMcap:
    """The :data:`attendant.experiments.trial.TrialRecording` that writes rosbag2 / MCAP folders."""
    return TrialMcap(path, scenario)
