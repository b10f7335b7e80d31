"""The safety layer: what keeps the robot from harm whatever the planner and the controller decide.

- :mod:`~attendant.safety.watchdog`: the sensor-health monitor; stale, missing or implausible
  scans or odometry stop (or slow) the robot before they can drive it.
- :mod:`~attendant.safety.separation`: speed and separation monitoring; the robot can always
  stop short of a person, and backs off from one who comes too close.
- :mod:`~attendant.safety.yielding`: getting out of the way of a person walking at the robot.
- :mod:`~attendant.safety.scan_points`: the scan end points (map frame) the checks look at.
- :mod:`~attendant.safety.layer`: the filter every command passes, combining the rules above
  with the map's and the seats' obstacles.
"""
