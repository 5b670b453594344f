"""One ROS 2 node's presence on Zenoh: its publishers and its subscription, with the keys of the
robot config's ``keys`` (``"bridge"`` or ``"rmw_zenoh"``).

With ``rmw_zenoh`` keys the node declares its liveliness tokens (the node, each publisher, each
subscribed topic), so that ``ros2 node list`` and ``ros2 topic list`` show it; every publication
carries an attachment (sequence number, source timestamp, GID), and every sample received has its
attachment read: a truncated one is counted and the sample dropped, sequence gaps are counted per
publisher, and a sample on one of its topics with another type hash is an error naming the topic
and both hashes. With ``bridge`` keys (``zenoh-bridge-ros2dds``) there are none of these.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from expnet.core.errors import ExpnetError
from expnet.ros2 import rmw
from expnet.ros2.config import RobotConfig, declare_publisher


class TypeHashError(ExpnetError, ValueError):
    """A topic's samples carry another type hash than the one this node expects."""


class Node:
    """A node on ``session`` (``name`` under the config's namespace).

    ``publisher(role)`` gives a function that publishes CDR bytes on a role's topic;
    ``subscribe(roles, receive)`` calls ``receive(role, data)`` for each sample on those topics,
    in the order they arrive; ``errors`` holds the first sample-level error (a wrong type hash).
    """

    def __init__(self, session: Any, config: RobotConfig, name: str) -> None:
        self.session, self.config = session, config
        self.rmw = config.keys == "rmw_zenoh"
        self.bad_attachments = 0
        self.sequence_gaps = 0
        self.error: str | None = None
        self._last: dict[bytes, int] = {}  # publisher GID → last sequence number seen
        self._lock = threading.Lock()
        self._declared: list[Any] = []
        self._entities = 0
        self._info = None
        if self.rmw:
            zid = str(session.info.zid())
            self._info = rmw.GraphNode(config.domain_id, zid, 0, rmw.qualified(config.namespace, ""), name)
            self._token(self._info.token())

    def _token(self, key: str) -> None:
        self._declared.append(self.session.liveliness().declare_token(key))

    def _entity(self, kind: str, role: str) -> str:
        assert self._info is not None
        self._entities += 1
        topic = self.config.topics[role]
        name = rmw.qualified(self.config.namespace, topic.name)
        token = self._info.endpoint_token(self._entities, kind, name, topic.type, self.config.distribution)
        self._token(token)
        return token

    def publisher(self, role: str) -> Callable[[bytes], None]:
        """A function that publishes one message (CDR bytes) on ``role``'s topic."""
        publisher = declare_publisher(self.session, self.config.key(role))
        self._declared.append(publisher)
        if not self.rmw:
            return lambda data: publisher.put(data)
        source = rmw.gid(self._entity("MP", role))
        sequence = [0]

        def put(data: bytes) -> None:
            sequence[0] += 1
            publisher.put(data, attachment=rmw.attachment(sequence[0], time.time_ns(), source))

        return put

    def subscribe(self, roles: list[str], receive: Callable[[str, bytes], None]) -> None:
        """Call ``receive(role, data)`` for every sample on the roles' topics."""
        # one subscriber for all the roles: its callback sees the topics in the order they were
        # sent. For one role it listens to that topic alone, so that a node does not receive its
        # own publications (Zenoh delivers them locally too: sim-robot's images, every frame).
        if not self.rmw:
            keys = {self.config.key(role): role for role in roles}
            namespace = self.config.namespace.strip("/")
            pattern = next(iter(keys)) if len(keys) == 1 else f"{namespace}/**" if namespace else "**"

            def on_bridge(sample: Any) -> None:
                role = keys.get(str(sample.key_expr))
                if role is not None:
                    receive(role, sample.payload.to_bytes())

            self._declared.append(self.session.declare_subscriber(pattern, on_bridge))
            return
        topics = {}
        for role in roles:
            topic = self.config.topics[role]
            expected = rmw.type_hash(topic.type, self.config.distribution)
            topics[rmw.qualified(self.config.namespace, topic.name)] = (
                role,
                rmw.dds_type(topic.type),
                expected,
            )
            self._entity("MS", role)

        def on_rmw(sample: Any) -> None:
            try:
                _, name, kind, seen = rmw.split_key(str(sample.key_expr))
            except ValueError:
                return
            entry = topics.get(name)
            if entry is None:
                return  # a topic this node does not read
            role, want_kind, expected = entry
            if kind != want_kind or seen != expected:
                with self._lock:
                    if self.error is None:
                        self.error = f"{name}: type {want_kind} with hash {expected} expected, got {kind} with hash {seen}"
                return
            if not self._check(sample.attachment):
                return
            receive(role, sample.payload.to_bytes())

        domain = self.config.domain_id
        pattern = f"{domain}/{next(iter(topics)).lstrip('/')}/**" if len(topics) == 1 else f"{domain}/**"
        self._declared.append(self.session.declare_subscriber(pattern, on_rmw))

    def _check(self, attachment: Any) -> bool:
        """Read a sample's attachment: count a sequence gap; ``False`` (counted) if it is damaged."""
        try:
            sequence, _, source = rmw.read_attachment(b"" if attachment is None else attachment.to_bytes())
        except rmw.AttachmentError:
            with self._lock:
                self.bad_attachments += 1
            return False
        with self._lock:
            last = self._last.get(source)
            if last is not None and sequence > last + 1:
                self.sequence_gaps += sequence - last - 1
            self._last[source] = max(sequence, last or 0)
        return True

    def close(self) -> None:
        """Undeclare every publisher, subscriber and token (Zenoh withdraws tokens at exit anyway)."""
        for declared in reversed(self._declared):
            declared.undeclare()
        self._declared.clear()
