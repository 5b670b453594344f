"""What a ROS 2 node on ``rmw_zenoh_cpp`` puts on Zenoh, besides its CDR: keys, type hashes,
attachments and graph tokens (written from rmw_zenoh's design document, checked against
``zenoh-ros2-sdk`` in the tests).

- **Data keys**: ``<domain>/<topic>/<type>/<type hash>``, the topic fully qualified (namespace
  folded in) without its leading ``/``, the type in DDS form (``geometry_msgs::msg::dds_::Twist_``)
  and the hash REP 2011's ``RIHS01_<64 hex>``, computed by ``rosbags`` from the distribution's own
  definitions.
- **Attachments**: every publication carries its sequence number and source timestamp (int64,
  little endian) and its publisher's 16-byte GID (a length, then the bytes).
- **Graph**: liveliness tokens ``@ros2_lv/<domain>/<session>/<node>/<entity>/<kind>/<enclave>/
  <namespace>/<node name>[/<topic>/<type>/<hash>/<qos>]`` for the node (``NN``) and each publisher
  (``MP``) and subscription (``MS``), names with ``/`` mangled to ``%``: what ``ros2 node list`` and
  ``ros2 topic list`` read. Zenoh withdraws them when the session ends, however it ends.
"""

from __future__ import annotations

import hashlib
import struct
from dataclasses import dataclass
from functools import cache
from typing import Any

from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_typestore

from expnet.core.errors import ExpnetError
from expnet.ros2 import messages as m

DISTRIBUTIONS = {"humble": Stores.ROS2_HUMBLE, "jazzy": Stores.ROS2_JAZZY, "kilted": Stores.ROS2_KILTED}
ADMIN_SPACE = "@ros2_lv"
GID_SIZE = 16
# rmw_zenoh's QoS in a token: reliability:durability:history,depth:deadline:lifespan:liveliness,
# each field empty where it is the default (reliable, volatile, keep last, infinite, automatic)
DEFAULT_QOS = "::,10:,:,:,,"


class AttachmentError(ExpnetError, ValueError):
    """Bytes that are not an rmw_zenoh attachment."""


@cache
def store(distribution: str) -> Any:
    """The ``rosbags`` typestore of a ROS 2 distribution, with ``p2os_msgs`` registered."""
    if distribution not in DISTRIBUTIONS:
        raise ExpnetError(f"ROS 2 distribution {distribution!r}: one of {', '.join(DISTRIBUTIONS)}")
    typestore = get_typestore(DISTRIBUTIONS[distribution])
    typestore.register(m.P2OS_TYPES)
    return typestore


@cache
def type_hash(msgtype: str, distribution: str = "jazzy") -> str:
    """REP 2011's RIHS01 hash of a message type, e.g. ``RIHS01_9c45…`` for ``geometry_msgs/msg/Twist``."""
    return str(store(distribution).hash_rihs01(msgtype))


def dds_type(msgtype: str) -> str:
    """``geometry_msgs/msg/Twist`` → ``geometry_msgs::msg::dds_::Twist_``."""
    package, kind, name = msgtype.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def qualified(namespace: str, topic: str) -> str:
    """The fully qualified topic name: ``/robot1/cmd_vel`` (``/cmd_vel`` without a namespace)."""
    parts = [p for p in (namespace.strip("/"), topic.strip("/")) if p]
    return "/" + "/".join(parts)


def data_key(domain: int, namespace: str, topic: str, msgtype: str, distribution: str = "jazzy") -> str:
    """A topic's Zenoh key as ``rmw_zenoh_cpp`` forms it."""
    name = qualified(namespace, topic).lstrip("/")
    return f"{domain}/{name}/{dds_type(msgtype)}/{type_hash(msgtype, distribution)}"


def split_key(key: str) -> tuple[int, str, str, str]:
    """A data key's (domain, qualified topic, DDS type, type hash); ``ValueError`` if it is none."""
    parts = key.split("/")
    if len(parts) < 4 or not parts[0].isdigit():
        raise ValueError(f"{key!r} is not an rmw_zenoh data key")
    return int(parts[0]), "/" + "/".join(parts[1:-2]), parts[-2], parts[-1]


def mangle(name: str) -> str:
    """A name inside a token: ``/`` → ``%``; empty, or just ``/``, is ``%``."""
    return "%" if name in ("", "/") else name.replace("/", "%")


@dataclass(frozen=True)
class GraphNode:
    """A node as the graph knows it: its domain, its session's id, its number in the session,
    its namespace and name."""

    domain: int
    session: str
    id: int
    namespace: str
    name: str
    enclave: str = ""

    def _prefix(self, entity: int, kind: str) -> str:
        return (
            f"{ADMIN_SPACE}/{self.domain}/{self.session}/{self.id}/{entity}/{kind}/{mangle(self.enclave)}/"
            f"{mangle(self.namespace)}/{mangle(self.name)}"
        )

    def token(self) -> str:
        """The node's liveliness token (``NN``)."""
        return self._prefix(self.id, "NN")

    def endpoint_token(
        self,
        entity: int,
        kind: str,
        topic: str,
        msgtype: str,
        distribution: str = "jazzy",
        qos: str = DEFAULT_QOS,
    ) -> str:
        """A publisher's (``MP``) or subscription's (``MS``) token on ``topic`` (fully qualified)."""
        if kind not in ("MP", "MS"):
            raise ValueError(f"an endpoint is MP or MS, not {kind!r}")
        return (
            f"{self._prefix(entity, kind)}/{mangle(topic)}/{dds_type(msgtype)}/"
            f"{type_hash(msgtype, distribution)}/{qos}"
        )


def gid(token: str) -> bytes:
    """A publisher's 16-byte GID, from its token (unique in the graph as the token is)."""
    return hashlib.sha256(token.encode()).digest()[:GID_SIZE]


def attachment(sequence: int, timestamp_ns: int, source: bytes) -> bytes:
    """An rmw_zenoh attachment: sequence number, source timestamp (int64 LE), GID (length, bytes)."""
    return struct.pack("<qqB", sequence, timestamp_ns, len(source)) + source


def read_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence number, source timestamp in ns, GID) of an attachment; ``AttachmentError`` if the
    bytes are too short for what they announce."""
    if len(data) < 17:
        raise AttachmentError(f"an attachment of {len(data)} bytes is too short (at least 17)")
    sequence, stamp = struct.unpack_from("<qq", data)
    length, shift, at = 0, 0, 16
    while True:  # the GID's length, LEB128 (one byte below 128)
        if at >= len(data):
            raise AttachmentError("an attachment ends inside its GID's length")
        byte = data[at]
        at += 1
        length |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            break
    if len(data) < at + length:
        raise AttachmentError(f"an attachment announces a {length}-byte GID but holds {len(data) - at}")
    return sequence, stamp, bytes(data[at : at + length])


def msg_text(msgtype: str, distribution: str = "jazzy") -> str:
    """A type's ROS 2 ``.msg`` definition, written from the typestore (``builtin_interfaces/Time``
    where ROS 1 had ``time``), for a client that computes hashes from ``.msg`` files."""
    consts, fields = store(distribution).fielddefs[msgtype]
    lines = [f"{kind} {name}={value}" for name, kind, value in consts]
    for name, desc in fields:
        lines.append(f"{_field_type(desc)} {name}")
    return "\n".join(lines) + "\n"


def _field_type(desc: Any) -> str:
    node, detail = desc
    if node == Nodetype.BASE:
        base, bound = detail
        return f"{base}<={bound}" if bound else base
    if node == Nodetype.NAME:
        package, _, name = detail.split("/")
        return f"{package}/{name}"
    sub, size = detail
    if node == Nodetype.ARRAY:
        return f"{_field_type(sub)}[{size}]"
    return f"{_field_type(sub)}[<={size}]" if size else f"{_field_type(sub)}[]"


def dependencies(msgtype: str, distribution: str = "jazzy") -> list[str]:
    """Every type a message type nests, depth first, each once."""
    found: list[str] = []

    def walk(desc: Any) -> None:
        node, detail = desc
        if node == Nodetype.NAME:
            if detail not in found:
                found.append(detail)
                for _, inner in store(distribution).fielddefs[detail][1]:
                    walk(inner)
        elif node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            walk(detail[0])

    for _, desc in store(distribution).fielddefs[msgtype][1]:
        walk(desc)
    return found
