"""A robot's ROS 2 topics and Zenoh connection, from a TOML robot config (docs/ros2.md).

Keys follow ``zenoh-bridge-ros2dds`` by default (``keys = "bridge"``): a topic ``/pose`` is the key
``pose``, under an optional namespace (``robot1/pose``). With ``keys = "rmw_zenoh"`` they are those
of a ROS 2 node on ``rmw_zenoh_cpp`` (``expnet.ros2.rmw``): ``0/pose/nav_msgs::msg::dds_::Odometry_/
RIHS01_…``, in ``domain_id``, with the type hashes of ``distribution``'s definitions. The defaults are the ``p2os2`` Pioneer driver's topics and a standard
camera driver's ``image_raw``. Multicast scouting stays off unless the robot config turns it on;
without a Zenoh config file the session connects to (or, for ``sim-robot``, listens on)
``tcp/127.0.0.1:7447``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomllib

from expnet.core.errors import ExpnetError
from expnet.ros2 import messages as m
from expnet.ros2 import rmw

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
KEYS = ("bridge", "rmw_zenoh")
PIONEER_LIMITS = (1200.0, 300.0)  # the Pioneer 3-DX's top speeds: mm/s, deg/s

ROLES: dict[str, tuple[str, tuple[str, ...]]] = {  # role: (default topic, the types it may have)
    "cmd_vel": ("cmd_vel", (m.TWIST,)),
    "odometry": ("pose", (m.ODOMETRY,)),
    "gripper": ("gripper_state", (m.GRIPPER,)),
    "scan": ("scan", (m.LASER_SCAN,)),
    "image": ("image_raw", (m.IMAGE, m.COMPRESSED_IMAGE)),
    "placed": ("experimenter/placed", (m.COUNT,)),
}


class ConfigError(ExpnetError, ValueError):
    """A robot config that cannot be used."""


@dataclass(frozen=True)
class Topic:
    """A ROS 2 topic: its name and its message type (e.g. ``geometry_msgs/msg/Twist``)."""

    name: str
    type: str


@dataclass(frozen=True)
class RobotConfig:
    """Where a robot's topics are and how to reach them.

    Attributes:
        topics: role → topic (``cmd_vel``, ``odometry``, ``gripper``, ``scan``, ``image``, and
            ``placed``: the count of the experimenter's placements, which only ``sim-robot`` sends).
        namespace: put before every key (``zenoh-bridge-ros2dds``' ``namespace``).
        zenoh_config: a Zenoh configuration file (JSON5): endpoints, TLS, user and password.
        endpoints: used when there is no ``zenoh_config``: where ``run`` connects, ``sim-robot`` listens.
        multicast_scouting: Zenoh's multicast scouting (off: traffic only to the endpoints).
        stale_s: odometry or break-beam older than this is refused.
        image_timeout_s: how long ``sense`` waits for a new camera image before counting it dropped.
        limits: (mm/s, deg/s): a command beyond them is refused.
        keys: ``"bridge"`` (``zenoh-bridge-ros2dds``) or ``"rmw_zenoh"`` (``rmw_zenoh_cpp``).
        domain_id: the ROS domain (``rmw_zenoh`` keys only).
        distribution: whose message definitions give the type hashes (``rmw_zenoh`` keys only).
    """

    topics: dict[str, Topic] = field(
        default_factory=lambda: {role: Topic(name, types[0]) for role, (name, types) in ROLES.items()}
    )
    namespace: str = ""
    zenoh_config: Path | None = None
    endpoints: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    multicast_scouting: bool = False
    stale_s: float = 0.5
    image_timeout_s: float = 1.0
    limits: tuple[float, float] = PIONEER_LIMITS
    keys: str = "bridge"
    domain_id: int = 0
    distribution: str = "jazzy"

    def key(self, role: str) -> str:
        """The Zenoh key expression of a role's topic."""
        topic = self.topics[role]
        if self.keys == "rmw_zenoh":
            return rmw.data_key(self.domain_id, self.namespace, topic.name, topic.type, self.distribution)
        name = topic.name.strip("/")
        return f"{self.namespace.strip('/')}/{name}" if self.namespace.strip("/") else name

    @classmethod
    def from_toml(cls, path: str | Path) -> RobotConfig:
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"robot config {path}: no such file") from None
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
            raise ConfigError(f"robot config {path}: {err}") from None
        return cls.from_dict(data, base=path.parent, where=str(path))

    @classmethod
    def from_dict(
        cls, data: dict[str, Any], base: Path = Path("."), where: str = "robot config"
    ) -> RobotConfig:
        known = {"topics", "namespace", "zenoh_config", "endpoints", "multicast_scouting", "stale_s",
                 "image_timeout_s", "limits", "keys", "domain_id", "distribution"}  # fmt: skip
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})")
        default = cls()
        topics = dict(default.topics)
        given = data.get("topics", {})
        if not isinstance(given, dict):
            raise ConfigError(f"{where}: [topics] must be a table")
        for role, spec in given.items():
            if role not in ROLES:
                raise ConfigError(f"{where}: unknown topic role {role!r} (known: {', '.join(ROLES)})")
            spec = {"name": spec} if isinstance(spec, str) else spec
            if not isinstance(spec, dict) or not isinstance(spec.get("name", ""), str):
                raise ConfigError(f"{where}: topics.{role} must be a name or {{name = ..., type = ...}}")
            name, kind = spec.get("name", topics[role].name), spec.get("type", ROLES[role][1][0])
            if kind not in ROLES[role][1]:
                raise ConfigError(
                    f"{where}: topics.{role}.type {kind!r} must be one of {', '.join(ROLES[role][1])}"
                )
            if not name.strip("/"):
                raise ConfigError(f"{where}: topics.{role}.name is empty")
            topics[role] = Topic(name, kind)
        zenoh_config = data.get("zenoh_config")
        endpoints = data.get("endpoints", list(default.endpoints))
        if not isinstance(endpoints, list) or not all(isinstance(e, str) for e in endpoints):
            raise ConfigError(f"{where}: endpoints must be a list of strings like {DEFAULT_ENDPOINT!r}")
        numbers = {}
        for name in ("stale_s", "image_timeout_s"):
            value = data.get(name, getattr(default, name))
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ConfigError(f"{where}: {name} must be a number > 0, got {value!r}")
            numbers[name] = float(value)
        limits = data.get("limits", list(default.limits))
        if not (isinstance(limits, list) and len(limits) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and x > 0 for x in limits)):  # fmt: skip
            raise ConfigError(f"{where}: limits must be [mm/s, deg/s], both > 0, got {limits!r}")
        scouting = data.get("multicast_scouting", False)
        if not isinstance(scouting, bool):
            raise ConfigError(f"{where}: multicast_scouting must be true or false")
        namespace = data.get("namespace", "")
        if not isinstance(namespace, str):
            raise ConfigError(f"{where}: namespace must be a string")
        keys = data.get("keys", default.keys)
        if keys not in KEYS:
            raise ConfigError(f"{where}: keys must be one of {', '.join(map(repr, KEYS))}, got {keys!r}")
        domain_id = data.get("domain_id", default.domain_id)
        if isinstance(domain_id, bool) or not isinstance(domain_id, int) or not 0 <= domain_id <= 232:
            raise ConfigError(f"{where}: domain_id must be an integer from 0 to 232, got {domain_id!r}")
        distribution = data.get("distribution", default.distribution)
        if distribution not in rmw.DISTRIBUTIONS:
            raise ConfigError(
                f"{where}: distribution must be one of {', '.join(rmw.DISTRIBUTIONS)}, got {distribution!r}"
            )
        return cls(
            topics=topics, namespace=namespace, keys=keys, domain_id=domain_id, distribution=distribution,
            zenoh_config=None if zenoh_config is None else base / str(zenoh_config),
            endpoints=tuple(endpoints), multicast_scouting=scouting, limits=(float(limits[0]), float(limits[1])),
            **numbers,
        )  # fmt: skip

    def with_endpoint(self, endpoint: str | None) -> RobotConfig:
        """This config with one endpoint in place of its own (``--endpoint``)."""
        if endpoint is None:
            return self
        return RobotConfig(**{**self.__dict__, "endpoints": (endpoint,)})

    def with_keys(self, keys: str | None) -> RobotConfig:
        """This config with other keys (``--keys``)."""
        if keys is None:
            return self
        if keys not in KEYS:
            raise ConfigError(f"--keys must be one of {', '.join(KEYS)}, got {keys!r}")
        return RobotConfig(**{**self.__dict__, "keys": keys})


def open_session(config: RobotConfig, *, listen: bool) -> Any:
    """A Zenoh peer session: from ``config.zenoh_config`` if given, else listening on
    (``listen``) or connecting to ``config.endpoints``; multicast scouting as the config says."""
    import zenoh

    if config.zenoh_config is not None:
        try:
            z = zenoh.Config.from_file(str(config.zenoh_config))
        except Exception as err:  # zenoh raises its own ZError
            raise ConfigError(f"zenoh config {config.zenoh_config}: {err}") from None
    else:
        z = zenoh.Config()
        z.insert_json5("mode", json.dumps("peer"))
        z.insert_json5(
            "listen/endpoints" if listen else "connect/endpoints", json.dumps(list(config.endpoints))
        )
        if not listen:
            z.insert_json5("listen/endpoints", "[]")
    z.insert_json5("scouting/multicast/enabled", json.dumps(config.multicast_scouting))
    if not config.multicast_scouting:
        z.insert_json5("scouting/gossip/enabled", "false")
    try:
        return zenoh.open(z)
    except Exception as err:
        raise ConfigError(f"cannot open a Zenoh session on {', '.join(config.endpoints)}: {err}") from None


def declare_publisher(session: Any, key: str) -> Any:
    """A publisher that blocks rather than drops when the link is congested: a frame or a command
    is never lost silently (Zenoh's default for ``put`` is to drop)."""
    import zenoh

    return session.declare_publisher(key, congestion_control=zenoh.CongestionControl.BLOCK)
