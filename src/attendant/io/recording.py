"""Recording runs as rosbag2 bags (MCAP storage), written so that a crash loses nothing.

A recording is a rosbag2 folder, as ``ros2 bag record -s mcap -o NAME`` writes it::

    NAME/metadata.yaml    rosbag2 format (version 5, storage_identifier mcap, topics with
                          their offered QoS profiles, message counts, start and duration)
    NAME/NAME_0.mcap      ``ros2`` profile, ``ros2msg`` schemas, ``cdr`` messages

``ros2 bag info/play``, Foxglove, ``rosbags`` (``rosbags.rosbag2.Reader("NAME")``,
``AnyReader([Path("NAME")])``) and ``mcap`` open it. :meth:`McapRecorder.open` given
``NAME.mcap`` writes the folder ``NAME``.

Made to survive a kill or a full disk: messages are written unchunked and, after
every message, the file ends in a data-end record and a footer without summary, so the
``.mcap`` is a complete MCAP file at every moment between two writes (readers scan it
from the start; ``rosbags`` and ``mcap`` both do). The next message overwrites that
tail. ``metadata.yaml`` is written at open, again when a topic is added and every
second of recorded time, and finally at close with the exact counts, index and summary
of the MCAP. A killed writer leaves a folder that opens as is and yields every message
written; only the counts in ``metadata.yaml`` (what ``ros2 bag info`` and
``Reader.message_count`` report) lag by at most a second of recording
(:func:`recover_recording` rewrites the bag complete; ``ros2 bag reindex NAME`` the
metadata). A write that fails (disk full, I/O error) is logged once and stops the
recording; the caller keeps running; the file is cut back to its last whole message and
its tail rewritten, so what was written before stays readable. (``rosbags.rosbag2.Writer`` was not used: it keeps up
to 1 MiB of messages, and before the first chunk the schemas and channels, in memory,
and writes the footer and ``metadata.yaml`` only at close: killed, it left an empty file
or one ``rosbags`` could not open.)

:class:`RunRecorder` records a run without DDS (in-process, replay) under the topic
names and QoS the ROS 2 nodes use.

Parts, one module each, all importable from here:

- :mod:`attendant.io.mcap_file`: the file layout (a complete file after every write,
  record-by-record reading);
- :mod:`attendant.io.mcap_recorder`: :class:`McapRecorder`, :class:`RecorderConfig`,
  :func:`bag_folder`;
- :mod:`attendant.io.recording_reader`: :func:`read_recording`, :func:`recording_files`,
  :class:`RecordedMessage`;
- :mod:`attendant.io.recording_recovery`: :func:`recover_recording`,
  :class:`OutputRefusedError`;
- :mod:`attendant.io.run_recorder`: :class:`RunRecorder`.
"""

from attendant.io.mcap_file import TAIL as _TAIL
from attendant.io.mcap_file import CompleteFile as _CompleteFile
from attendant.io.mcap_recorder import (
    METADATA_PERIOD_NS,
    METADATA_VERSION,
    McapRecorder,
    RecorderConfig,
    bag_folder,
)
from attendant.io.recording_reader import RecordedMessage, read_recording, recording_files
from attendant.io.recording_recovery import OutputRefusedError, recover_recording
from attendant.io.run_recorder import RunRecorder

__all__ = [
    "METADATA_PERIOD_NS",
    "METADATA_VERSION",
    "_TAIL",
    "McapRecorder",
    "OutputRefusedError",
    "RecordedMessage",
    "RecorderConfig",
    "RunRecorder",
    "_CompleteFile",
    "bag_folder",
    "read_recording",
    "recording_files",
    "recover_recording",
]
