"""A small ROS 2-compatible node runtime over Cyclone DDS (no ROS installation needed).

One :class:`Node` owns a DDS participant on a domain (ROS_DOMAIN_ID), creates
publishers and subscriptions with ROS 2 topic names (``rt/<topic>``, after remapping)
and QoS (:mod:`attendant.io.ros2.qos`), and dispatches received samples to callbacks
in :meth:`Node.spin_once`, a single-threaded wait on a ``WaitSet`` with a timeout.

Bad input never stops the node: a sample that does not deserialize (malformed or
truncated), a callback that rejects a sample with :class:`ValueError` (oversized, not
finite, inconsistent), a peer publishing another type on a subscribed topic, or a
peer with incompatible QoS is logged (throttled, with counts) and skipped.

DDS configuration: ``CYCLONEDDS_URI`` when the user has set it; otherwise
:data:`LOOPBACK_CONFIG` (the content of ``config/cyclonedds-loopback.xml``): loopback
interface, no multicast, unicast discovery of peers on this machine only.
"""

from __future__ import annotations

import logging
import os
import struct
import time
from collections.abc import Callable, MutableMapping
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
from cyclonedds.core import DDSException, InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from attendant.errors import AttendantError
from attendant.io.recording import McapRecorder
from attendant.io.ros2.msgs import ros_type_of
from attendant.io.ros2.names import dds_topic_name, normalize_topic, remap
from attendant.io.ros2.qos import QosProfile, cyclone_qos

LOG = logging.getLogger("attendant.ros2")

LOOPBACK_CONFIG = """<?xml version="1.0" encoding="UTF-8"?>
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
"""
"""Cyclone DDS configuration used when ``CYCLONEDDS_URI`` is not set (same as ``config/cyclonedds-loopback.xml``)."""

MAX_DOMAIN_ID = 232
"""Largest DDS domain id ROS 2 allows (ports of higher ids overflow the UDP range)."""

_DESERIALIZE_ERRORS = (struct.error, ValueError, IndexError, UnicodeDecodeError, TypeError, OverflowError, MemoryError)
"""What a Cyclone IDL ``deserialize`` raises on bytes that do not match the type."""

STATUS_CHECK_PERIOD_S = 0.5
"""How often (wall s) a spinning node looks for peers of another type or incompatible QoS."""

T = TypeVar("T", bound=IdlStruct)

_POLICY_NAMES = {
    2: "durability (a volatile writer cannot serve a transient-local reader)",
    11: "reliability (a best-effort writer cannot serve a reliable reader)",
    13: "history",
    23: "data representation",
    24: "type consistency (the peer's type differs)",
}
"""DDS QoS policy ids named in incompatible-QoS reports."""


@dataclass(frozen=True)
class NodeConfig:
    """Where a node lives on the DDS graph.

    Attributes:
        name: node name, for logs.
        domain_id: DDS domain (``ROS_DOMAIN_ID``), 0-232.
        remaps: ``(from, to)`` topic renames, applied to every topic the node uses.
        dds_config: Cyclone XML (or ``file://`` URI) to use; None: ``CYCLONEDDS_URI`` when
            set, else :data:`LOOPBACK_CONFIG`.
        log_interval_s: least time between two log lines about the same problem (s).
    """

    name: str
    domain_id: int = 0
    remaps: tuple[tuple[str, str], ...] = ()
    dds_config: str | None = None
    log_interval_s: float = 5.0

    def __post_init__(self) -> None:
        if not 0 <= self.domain_id <= MAX_DOMAIN_ID:
            raise ValueError(f"domain_id must be in 0..{MAX_DOMAIN_ID}, got {self.domain_id}")
        if self.log_interval_s < 0:
            raise ValueError(f"log_interval_s must be >= 0, got {self.log_interval_s}")
        for src, dst in self.remaps:
            normalize_topic(src)
            normalize_topic(dst)


def apply_dds_config(config: NodeConfig, environ: MutableMapping[str, str] = os.environ) -> str:
    """Set ``CYCLONEDDS_URI`` for the nodes of this process and return it.

    ``config.dds_config`` when given; else the user's ``CYCLONEDDS_URI`` when set; else
    :data:`LOOPBACK_CONFIG`. Cyclone reads it when the process's first participant on a
    domain is created; later nodes on that domain share the domain and its configuration.
    """
    if config.dds_config is not None:
        environ["CYCLONEDDS_URI"] = config.dds_config
    elif not environ.get("CYCLONEDDS_URI"):
        environ["CYCLONEDDS_URI"] = LOOPBACK_CONFIG
    return environ["CYCLONEDDS_URI"]


@dataclass
class TopicStats:
    """Counts of one subscription: samples delivered, undecodable, and rejected by the callback.

    ``take_s`` and ``callback_s``: wall time (s) spent taking and deserialising its
    samples, and in its callback, summed over the samples received.
    """

    received: int = 0
    malformed: int = 0
    rejected: int = 0
    take_s: float = 0.0
    callback_s: float = 0.0

    def mean_us(self) -> dict[str, float | None]:
        """Mean take (deserialisation) and callback time per received sample (us)."""
        n = self.received
        return {
            "take_us": round(self.take_s / n * 1e6, 1) if n else None,
            "callback_us": round(self.callback_s / n * 1e6, 1) if n else None,
        }


class _Throttle:
    """Logs one line per key at most every ``interval_s`` seconds, counting the lines it held back."""

    def __init__(self, interval_s: float) -> None:
        self._interval_s = interval_s
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def warning(self, key: str, message: str, *args: object) -> None:
        now = time.monotonic()
        last = self._last.get(key)
        if last is not None and now - last < self._interval_s:
            self._held[key] = self._held.get(key, 0) + 1
            return
        held = self._held.pop(key, 0)
        self._last[key] = now
        suffix = f" (and {held} more since the last report)" if held else ""
        LOG.warning(message + suffix, *args)


class Publisher(Generic[T]):
    """Publishes one message type on one topic; optionally records what it sends."""

    def __init__(
        self, writer: DataWriter[T], topic: str, ros_type: str, profile: QosProfile, recorder: McapRecorder | None
    ) -> None:
        self.topic = topic
        self.ros_type = ros_type
        self.profile = profile
        self._writer = writer
        self._recorder = recorder

    def publish(self, msg: T, record_ns: int | None = None, source_ns: int | None = None, record: bool = True) -> None:
        """Send ``msg``; record it at ``record_ns`` (default: now, ns since the epoch) when recording.

        ``source_ns`` sets the sample's DDS source timestamp (default: now); the attendant
        stamps its per-frame outputs with the frame's time, so that a reader can tell
        which frame a command answers (``sample_info.source_timestamp``). ``record``
        False: not recorded (a message sent again).
        """
        if source_ns is None:
            self._writer.write(msg)
        else:
            self._writer.write(msg, timestamp=max(0, source_ns))
        if self._recorder is not None and record:
            stamp = time.time_ns() if record_ns is None else record_ns
            self._recorder.write_cdr(self.topic, self.ros_type, stamp, msg.serialize(), self.profile)

    @property
    def matched_subscriptions(self) -> int:
        """Number of readers currently matched (0 until discovery completes)."""
        return len(self._writer.get_matched_subscriptions())


@dataclass
class Subscription:
    """A reader on one topic and the callback its samples go to."""

    topic: str
    ros_type: str
    dds_type: str
    profile: QosProfile
    reader: DataReader[Any]
    condition: ReadCondition
    callback: Callable[[Any], None]
    record: bool
    stats: TopicStats = field(default_factory=TopicStats)
    incompatible_qos: int = 0

    @property
    def matched_publications(self) -> int:
        """Number of writers currently matched (0 until discovery completes)."""
        return len(self.reader.get_matched_publications())


class Node:
    """A DDS participant with ROS 2 naming; single-threaded (call :meth:`spin_once` in a loop)."""

    def __init__(self, config: NodeConfig, recorder: McapRecorder | None = None) -> None:
        self.config = config
        self.recorder = recorder
        self._remaps = dict((normalize_topic(a), normalize_topic(b)) for a, b in config.remaps)
        uri = apply_dds_config(config)
        try:
            self.participant = DomainParticipant(config.domain_id)
        except DDSException as exc:
            shown = "the built-in loopback configuration" if uri == LOOPBACK_CONFIG else f"CYCLONEDDS_URI={uri!r}"
            raise AttendantError(f"cannot join DDS domain {config.domain_id} with {shown}: {exc}") from None
        self._waitset = WaitSet(self.participant)
        self._throttle = _Throttle(config.log_interval_s)
        self._topics: dict[str, Topic[Any]] = {}
        self._subscriptions: list[Subscription] = []
        self._by_condition: dict[int, Subscription] = {}
        self._publication_reader = BuiltinDataReader(self.participant, BuiltinTopicDcpsPublication)
        self._last_status_check = time.monotonic()
        self._closed = False

    def resolve(self, topic: str) -> str:
        """The topic name after this node's remapping rules."""
        return remap(topic, self._remaps)

    def _topic(self, name: str, msg_type: type[T]) -> Topic[T]:
        dds_name = dds_topic_name(name)
        existing = self._topics.get(dds_name)
        if existing is not None:
            if existing.data_type is not msg_type:
                raise ValueError(f"topic {name!r} is already used with type {existing.data_type.__name__}")
            return existing
        topic: Topic[T] = Topic(self.participant, dds_name, msg_type)
        self._topics[dds_name] = topic
        return topic

    def publisher(
        self, topic: str, msg_type: type[T], profile: QosProfile = QosProfile.DEFAULT, record: bool = True
    ) -> Publisher[T]:
        """A publisher of ``msg_type`` on ``topic`` (remapped); its messages are recorded if ``record``."""
        name = self.resolve(topic)
        writer = DataWriter(self.participant, self._topic(name, msg_type), qos=cyclone_qos(profile))
        return Publisher(writer, name, ros_type_of(msg_type), profile, self.recorder if record else None)

    def subscribe(
        self,
        topic: str,
        msg_type: type[T],
        callback: Callable[[T], None],
        profile: QosProfile = QosProfile.DEFAULT,
        record: bool = False,
    ) -> Subscription:
        """Deliver samples of ``msg_type`` on ``topic`` (remapped) to ``callback`` in :meth:`spin_once`.

        ``callback`` may raise :class:`ValueError` to reject a sample (it is logged and counted).
        Received samples are recorded if ``record``.
        """
        name = self.resolve(topic)
        reader = DataReader(self.participant, self._topic(name, msg_type), qos=cyclone_qos(profile))
        condition = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        self._waitset.attach(condition)
        sub = Subscription(
            topic=name,
            ros_type=ros_type_of(msg_type),
            dds_type=msg_type.__idl__.idl_transformed_typename,
            profile=profile,
            reader=reader,
            condition=condition,
            callback=callback,
            record=record,
        )
        self._subscriptions.append(sub)
        self._by_condition[id(condition)] = sub
        return sub

    @property
    def subscriptions(self) -> tuple[Subscription, ...]:
        """The node's subscriptions, in creation order."""
        return tuple(self._subscriptions)

    def spin_once(self, timeout_s: float, max_per_topic: int = 64) -> int:
        """Wait up to ``timeout_s`` for data, then dispatch what arrived; returns the samples delivered."""
        if self._closed:
            raise RuntimeError("node is closed")
        self._waitset.wait(duration(seconds=max(0.0, timeout_s)))
        delivered = 0
        for sub in self._subscriptions:
            delivered += self._drain(sub, max_per_topic)
        now = time.monotonic()
        if now - self._last_status_check > STATUS_CHECK_PERIOD_S:
            # Discovery and QoS events are rare: checked once a period, off the per-sample path.
            self._last_status_check = now
            self._check_publications()
            self._check_qos()
        return delivered

    def _drain(self, sub: Subscription, limit: int) -> int:
        delivered = 0
        for _ in range(limit):
            t0 = time.perf_counter()
            try:
                samples = sub.reader.take(N=1, condition=sub.condition)
            except _DESERIALIZE_ERRORS as exc:
                sub.stats.malformed += 1
                self._throttle.warning(
                    f"malformed:{sub.topic}",
                    "%s: dropped a malformed %s sample on /%s (%s: %s); %d so far",
                    self.config.name,
                    sub.ros_type,
                    sub.topic,
                    type(exc).__name__,
                    exc,
                    sub.stats.malformed,
                )
                continue
            if not samples:
                break
            msg = samples[0]
            if not getattr(msg.sample_info, "valid_data", True):
                continue
            t1 = time.perf_counter()
            sub.stats.received += 1
            sub.stats.take_s += t1 - t0
            if sub.record and self.recorder is not None:
                self.recorder.write_cdr(sub.topic, sub.ros_type, time.time_ns(), msg.serialize(), sub.profile)
            try:
                sub.callback(msg)
            except ValueError as exc:
                sub.stats.rejected += 1
                self._throttle.warning(
                    f"rejected:{sub.topic}",
                    "%s: rejected a %s sample on /%s: %s; %d so far",
                    self.config.name,
                    sub.ros_type,
                    sub.topic,
                    exc,
                    sub.stats.rejected,
                )
                continue
            finally:
                sub.stats.callback_s += time.perf_counter() - t1
            delivered += 1
        return delivered

    def _check_publications(self) -> None:
        try:
            found = self._publication_reader.take(N=64)
        except DDSException:
            return
        wanted = {dds_topic_name(s.topic): s for s in self._subscriptions}
        for endpoint in found:
            sub = wanted.get(getattr(endpoint, "topic_name", ""))
            if sub is not None and endpoint.type_name != sub.dds_type:
                self._throttle.warning(
                    f"type:{sub.topic}:{endpoint.type_name}",
                    "%s: a peer publishes /%s as %s; this node expects %s and ignores it",
                    self.config.name,
                    sub.topic,
                    endpoint.type_name,
                    sub.dds_type,
                )

    def _check_qos(self) -> None:
        for sub in self._subscriptions:
            status = sub.reader.get_requested_incompatible_qos_status()  # type: ignore[no-untyped-call]  # untyped in Cyclone DDS
            if status.total_count > sub.incompatible_qos:
                sub.incompatible_qos = status.total_count
                self._throttle.warning(
                    f"qos:{sub.topic}",
                    "%s: a publisher of /%s is incompatible with this %s reader: %s; not connected",
                    self.config.name,
                    sub.topic,
                    sub.profile.value,
                    _POLICY_NAMES.get(status.last_policy_id, f"QoS policy {status.last_policy_id}"),
                )

    def close(self) -> None:
        """Delete the participant and everything it created (peers see the node leave)."""
        if self._closed:
            return
        self._closed = True
        # cyclonedds has no public delete: ``__del__`` deletes the C entity (for the
        # participant, with every reader, writer and topic it owns) right now.
        self._waitset.__del__()
        self.participant.__del__()

    def __enter__(self) -> Node:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
