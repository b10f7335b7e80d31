"""ROS 2 compatibility over Cyclone DDS, with no ROS installation.

- :mod:`~attendant.io.ros2.msgs`: the ROS 2 message types as Cyclone IDL structs
  (type names ``<pkg>::msg::dds_::<Name>_``, XCDR1, no keys).
- :mod:`~attendant.io.ros2.conversions`: pure ``*_to_ros`` / ``*_from_ros`` pairs between
  the package's types and ROS messages (Cyclone IDL or ``rosbags`` objects).
- :mod:`~attendant.io.ros2.cdr`: fast CDR of the per-frame messages (scans, odometry, commands).
- :mod:`~attendant.io.ros2.qos`, :mod:`~attendant.io.ros2.node`: QoS conventions and a
  small single-threaded node runtime.
- :mod:`~attendant.io.ros2.stack`: the :class:`Stack` protocol the attendant node runs;
  :mod:`~attendant.io.ros2.attendant_stack`: the closed-loop attendant as one, with its localiser.
- :mod:`~attendant.io.ros2.sim_node`, :mod:`~attendant.io.ros2.attendant_node`: the
  simulator and the attendant as ROS 2 nodes; :mod:`~attendant.io.ros2.stack_builder`: the
  attendant's stack built off the node's thread; :mod:`~attendant.io.ros2.seats`: the
  registered seats on the wire (``seats``, JSON in ``std_msgs/String``).
- :mod:`~attendant.io.ros2.replay`: a stack run on a recorded bag (no DDS), with what the
  bag holds (:mod:`~attendant.io.ros2.replay_inputs`) and its map checked against the scans
  (:mod:`~attendant.io.ros2.map_check`).
- :mod:`~attendant.io.ros2.closed_loop`: a trial over DDS judged as the in-process trial is.
- :mod:`~attendant.io.ros2.live_view`: a listening node that logs a run to Rerun (``viz`` extra).
- :mod:`~attendant.io.ros2.names`: ``rt/<topic>`` and ``pkg::msg::dds_::Name_`` naming, remapping.

Only :mod:`msgs`, :mod:`node` and the node modules import ``cyclonedds`` (the optional
``ros2`` extra; :mod:`qos` only inside ``cyclone_qos``); conversions, cdr, stack, seats,
stack_builder, map_check and replay work without it.
Usage and figures: ``docs/ros2.md``.
"""
