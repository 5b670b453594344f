"""rmw_zenoh's keys, type hashes, attachments and graph, checked against zenoh-ros2-sdk: a client
nobody here wrote, which runs without ROS. It gets local .msg files (it would otherwise clone
them), and every session stays on loopback with multicast off."""

import json
import subprocess
import sys
import time

import pytest

from expnet.robot.protocol import FrameError
from expnet.ros2 import messages as m
from expnet.ros2 import rmw
from expnet.ros2.config import RobotConfig, declare_publisher, open_session
from expnet.ros2.robot import Ros2Robot
from tests.ros2.test_robot import free_endpoint, run_cli, wait_for

sdk = pytest.importorskip("zenoh_ros2_sdk")

TYPES = (m.TWIST, m.ODOMETRY, m.LASER_SCAN, m.IMAGE, m.COMPRESSED_IMAGE, m.GRIPPER, m.COUNT)
PUBLISHED = {  # REP 2011 hashes as public rmw_zenoh keys show them
    m.TWIST: "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    m.ODOMETRY: "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
}


@pytest.fixture(scope="module")
def messages_dir(tmp_path_factory):
    """Our types' ROS 2 .msg files, for the SDK's registry (it never goes to the network)."""
    root = tmp_path_factory.mktemp("msgs")
    for msgtype in {t for top in TYPES for t in (top, *rmw.dependencies(top))}:
        package, kind, name = msgtype.split("/")
        (root / package / kind).mkdir(parents=True, exist_ok=True)
        (root / package / kind / f"{name}.msg").write_text(rmw.msg_text(msgtype))
    return root


@pytest.fixture
def client(messages_dir, monkeypatch):
    """The SDK, pointed at our .msg files, on loopback; its session singleton reset after."""
    from zenoh_ros2_sdk import message_registry
    from zenoh_ros2_sdk.session import ZenohSession

    monkeypatch.setenv("GIT_ALLOW_PROTOCOL", "file")
    monkeypatch.setenv("ZENOH_CONFIG_OVERRIDE", "scouting/multicast/enabled=false")
    monkeypatch.setattr(message_registry, "_registry", None, raising=False)
    message_registry.get_registry(str(messages_dir))
    yield sdk
    if ZenohSession._instance is not None:
        ZenohSession._instance.close()
        ZenohSession._instance = None


def test_twist_and_odometry_hashes_are_the_published_ones_in_jazzy_and_kilted():
    for distribution in ("jazzy", "kilted"):
        for msgtype, published in PUBLISHED.items():
            assert rmw.type_hash(msgtype, distribution) == published


@pytest.mark.parametrize("msgtype", TYPES)
def test_every_types_hash_is_the_one_an_independent_implementation_computes(msgtype):
    from zenoh_ros2_sdk.utils import compute_type_hash_from_msg

    deps = {d: rmw.msg_text(d) for d in rmw.dependencies(msgtype)}
    assert compute_type_hash_from_msg(msgtype, rmw.msg_text(msgtype), deps) == rmw.type_hash(msgtype)


def test_msg_text_is_ros_2s_not_ros_1s():
    assert rmw.msg_text("std_msgs/msg/Header") == "builtin_interfaces/Time stamp\nstring frame_id\n"
    assert "float64[36] covariance" in rmw.msg_text("geometry_msgs/msg/PoseWithCovariance")
    assert rmw.dependencies(m.GRIPPER) == ["p2os_msgs/msg/GripState", "p2os_msgs/msg/LiftState"]


def test_data_keys_fold_in_the_domain_the_namespace_and_the_type():
    twist = "geometry_msgs::msg::dds_::Twist_/" + PUBLISHED[m.TWIST]
    assert rmw.data_key(0, "", "/cmd_vel", m.TWIST) == f"0/cmd_vel/{twist}"
    assert rmw.data_key(7, "/robot1", "cmd_vel", m.TWIST) == f"7/robot1/cmd_vel/{twist}"
    config = RobotConfig.from_dict({"keys": "rmw_zenoh", "domain_id": 3, "namespace": "p3dx"})
    assert config.key("odometry") == f"3/p3dx/pose/nav_msgs::msg::dds_::Odometry_/{PUBLISHED[m.ODOMETRY]}"
    assert rmw.split_key(config.key("odometry"))[:3] == (3, "/p3dx/pose", "nav_msgs::msg::dds_::Odometry_")
    assert RobotConfig().key("odometry") == "pose"  # the bridge's, still the default


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [("keys", "dds", "keys must be one of"), ("domain_id", 233, "domain_id must be an integer from 0 to 232"),
     ("distribution", "rolling", "distribution must be one of")],
)  # fmt: skip
def test_a_bad_keys_setting_is_refused_in_one_line(field, value, message):
    from expnet.ros2.config import ConfigError

    with pytest.raises(ConfigError, match=message):
        RobotConfig.from_dict({field: value})


def test_attachments_round_trip_and_read_as_the_sdk_reads_them(client):
    from zenoh_ros2_sdk.attachment import Attachment

    source = bytes(range(16))
    ours = rmw.attachment(41, 1_700_000_000_123_456_789, source)
    theirs = Attachment.from_bytes(ours)
    assert (theirs.sequence_id, theirs.timestamp_ns, theirs.gid) == (41, 1_700_000_000_123_456_789, source)
    assert rmw.read_attachment(Attachment(7, 5, source).to_bytes()) == (7, 5, source)
    for cut in (0, 16, 20):
        with pytest.raises(rmw.AttachmentError):
            rmw.read_attachment(ours[:cut])


def test_tokens_are_parsed_by_the_sdk_as_ours(client):
    from zenoh_ros2_sdk.discovery import _parse_liveliness_keyexpr
    from zenoh_ros2_sdk.qos import QosProfile

    node = rmw.GraphNode(0, "a1b2c3", 0, "/robot1", "expnet")
    assert node.token() == "@ros2_lv/0/a1b2c3/0/0/NN/%/%robot1/expnet"
    parsed = _parse_liveliness_keyexpr(node.endpoint_token(4, "MP", "/robot1/cmd_vel", m.TWIST))
    assert parsed["kind"] == "MP" and parsed["entity_id"] == 4 and parsed["node_name"] == "expnet"
    assert parsed["namespace"] == "/robot1" and parsed["qualified_name"] == "/robot1/cmd_vel"
    assert (
        parsed["dds_type"] == "geometry_msgs::msg::dds_::Twist_" and parsed["type_hash"] == PUBLISHED[m.TWIST]
    )
    assert QosProfile.decode(parsed["qos"]) == QosProfile()  # reliable, volatile, keep last 10


def _stamped(odometry):
    return (odometry.header.stamp.sec, odometry.header.stamp.nanosec), odometry.twist.twist.linear.x


def sim_robot(endpoint, *extra):
    return subprocess.Popen(
        [sys.executable, "-m", "expnet.cli", "sim-robot", "--keys", "rmw_zenoh", "--listen", endpoint, *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def test_the_sdk_drives_sim_robot_reads_its_topics_and_sees_its_graph_come_and_go(client):
    from zenoh_ros2_sdk import ROS2Publisher, ROS2Subscriber
    from zenoh_ros2_sdk.discovery import get_topic_info, get_topic_names_and_types
    from zenoh_ros2_sdk.session import ZenohSession

    endpoint = free_endpoint()
    port = int(endpoint.rsplit(":", 1)[1])
    server = sim_robot(endpoint, "--duration", "30", "--seed", "4")
    try:
        session = ZenohSession.get_instance("127.0.0.1", port)
        tokens = {"put": set(), "delete": set()}

        def graph(sample):
            kind = "delete" if str(sample.kind).endswith("DELETE") else "put"
            tokens[kind].add(str(sample.key_expr))

        watcher = session.liveliness.declare_subscriber("@ros2_lv/0/**", graph, history=True)
        assert wait_for(lambda: any("expnet_sim_robot" in t for t in tokens["put"]), timeout=20)
        odometry, beams = [], []
        subs = [
            ROS2Subscriber("/pose", m.ODOMETRY, lambda msg: odometry.append(msg), router_port=port),
            ROS2Subscriber("/gripper_state", m.GRIPPER, lambda msg: beams.append(msg), router_port=port),
        ]
        cmd = ROS2Publisher("/cmd_vel", m.TWIST, router_port=port)
        vector = session.store.types["geometry_msgs/msg/Vector3"]
        end = time.monotonic() + 3.0
        while time.monotonic() < end:  # 0.2 m/s forward, refreshed faster than the 200 ms watchdog
            cmd.publish(linear=vector(x=0.2, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=0.0))
            time.sleep(0.05)
        assert odometry and beams, "no messages from sim-robot reached the SDK's subscribers"

        speeds = [o.twist.twist.linear.x for o in odometry[-10:]]
        assert min(speeds) > 0.15, speeds  # the robot moved at about the commanded 0.2 m/s
        xs = [o.pose.pose.position.x for o in odometry]
        assert xs[-1] - xs[0] > 0.2  # and went somewhere
        assert all(isinstance(b.grip.inner_beam, bool) for b in beams)
        # the values we sent: sim-robot's own bytes, decoded by us, beside what the SDK decoded
        sent = {}
        raw = session.session.declare_subscriber(
            rmw.data_key(0, "", "/pose", m.ODOMETRY),
            lambda s: sent.setdefault(*_stamped(m.decode(s.payload.to_bytes(), m.ODOMETRY))),
        )
        assert wait_for(lambda: len(sent) >= 5, timeout=10)
        raw.undeclare()
        theirs = {(o.header.stamp.sec, o.header.stamp.nanosec): o.twist.twist.linear.x for o in odometry}
        common = set(sent) & set(theirs)
        assert len(common) >= 3 and all(theirs[t] == sent[t] for t in common)
        listed = dict(get_topic_names_and_types(router_port=port))
        for topic, msgtype in (("/pose", m.ODOMETRY), ("/gripper_state", m.GRIPPER), ("/scan", m.LASER_SCAN),
                               ("/image_raw", m.IMAGE), ("/cmd_vel", m.TWIST)):  # fmt: skip
            assert msgtype in listed[topic], (topic, listed)
        info = get_topic_info("/pose", router_port=port, verbose=True)
        ours = [p for p in info.publishers if p.node_name == "expnet_sim_robot"]
        assert ours and ours[0].type_hash == rmw.type_hash(m.ODOMETRY)
        info = get_topic_info("/cmd_vel", router_port=port, verbose=True)
        assert [s.node_name for s in info.subscribers] == ["expnet_sim_robot"]
        for s in subs:
            s.close()
        cmd.close()
    finally:
        server.terminate()  # as a process ends: its tokens must go with it
        server.communicate(timeout=30)
    ours = {t for t in tokens["put"] if "expnet_sim_robot" in t}
    assert len(ours) == 1 + 6  # the node, five publishers and one subscription
    assert wait_for(lambda: ours <= tokens["delete"], timeout=10), "tokens outlived sim-robot"
    watcher.undeclare()


def test_run_over_rmw_zenoh_keys_grounds_the_network_run_sim_grounds(tmp_path, client):
    grounded = tmp_path / "grounded.json"
    done = run_cli("run", "--robot", "sim", "--seed", "5", "--duration", "900", "--reaches", "10",
                   "--save-network", str(grounded))  # fmt: skip
    assert done.returncode == 0, done.stderr
    endpoint = free_endpoint()
    server = sim_robot(endpoint, "--lockstep", "--seed", "9", "--idle-timeout", "5")
    try:
        over = run_cli("run", "--robot", "ros2", "--keys", "rmw_zenoh", "--endpoint", endpoint, "--seed", "9",
                       "--network", str(grounded), "--reaches", "2", "--save-network", str(tmp_path / "rmw.json"))  # fmt: skip
    finally:
        _, err = server.communicate(timeout=30)
    assert over.returncode == 0, over.stderr
    assert "sequence gaps 0, damaged attachments 0" in over.stdout
    local = run_cli("run", "--robot", "sim", "--seed", "9", "--network", str(grounded), "--reaches", "2",
                    "--save-network", str(tmp_path / "sim.json"))  # fmt: skip
    assert local.returncode == 0, local.stderr
    assert json.loads((tmp_path / "rmw.json").read_text()) == json.loads((tmp_path / "sim.json").read_text())
    assert server.returncode == 0, err


@pytest.fixture
def rmw_pair():
    config = RobotConfig(keys="rmw_zenoh").with_endpoint(free_endpoint())
    side = open_session(config, listen=True)
    yield config, side
    side.close()


def odometry_bytes():
    return m.encode(m.odometry(100.0, 0.0, 1.0, (0.0, 0.0, 0.0)), m.ODOMETRY)


def test_a_wrong_type_hash_is_refused_naming_the_topic_and_both_hashes(rmw_pair):
    config, side = rmw_pair
    wrong = "RIHS01_" + "0" * 64
    publisher = declare_publisher(side, f"0/pose/nav_msgs::msg::dds_::Odometry_/{wrong}")
    robot = Ros2Robot(config)
    try:
        assert wait_for(lambda: (publisher.put(odometry_bytes(), attachment=rmw.attachment(1, 0, bytes(16))),
                                 robot.node.error is not None)[1])  # fmt: skip
        with pytest.raises(FrameError) as err:
            robot.sense()
        text = str(err.value)
        assert text.startswith("/pose: ") and rmw.type_hash(m.ODOMETRY) in text and wrong in text
        assert "\n" not in text
    finally:
        robot.close()
        publisher.undeclare()


def test_a_truncated_attachment_is_counted_and_dropped_and_gaps_are_counted(rmw_pair):
    config, side = rmw_pair
    publisher = declare_publisher(side, config.key("odometry"))
    robot = Ros2Robot(config)
    source = bytes(range(16))
    try:
        assert wait_for(
            lambda: (publisher.put(odometry_bytes(), attachment=b"\x01\x02"), robot.bad_attachments > 0)[1]
        )
        assert "odometry" not in robot._latest  # dropped
        for sequence in (1, 2, 5):  # 3 and 4 never came
            publisher.put(odometry_bytes(), attachment=rmw.attachment(sequence, 0, source))
        assert wait_for(lambda: robot.sequence_gaps == 2)
        assert "odometry" in robot._latest
    finally:
        robot.close()
        publisher.undeclare()


def test_sim_robot_stops_in_one_line_on_a_cmd_vel_with_a_wrong_type_hash():
    """0.8's server read neither the node's error nor its damaged attachments: a ``cmd_vel`` with
    another type hash was dropped and the robot served on, commanded by nobody."""
    from expnet.core.errors import ExpnetError
    from expnet.core.params import Params
    from expnet.core.seeds import generators
    from expnet.ros2.server import SimRobotServer
    from expnet.sim.staged import StagedPioneer

    config = RobotConfig(keys="rmw_zenoh").with_endpoint(free_endpoint())
    session = open_session(config, listen=True)
    staged = StagedPioneer("open_floor", generators(0, "hash", 3), Params())
    server = SimRobotServer(staged, config, session)
    side = open_session(config, listen=False)
    wrong = "RIHS01_" + "f" * 64
    publisher = declare_publisher(side, f"0/cmd_vel/geometry_msgs::msg::dds_::Twist_/{wrong}")
    twist = m.encode(m.twist(100.0, 0.0), m.TWIST)
    try:
        assert wait_for(lambda: (publisher.put(twist, attachment=rmw.attachment(1, 0, bytes(16))),
                                 server.node.error is not None)[1])  # fmt: skip
        with pytest.raises(ExpnetError) as err:
            server.serve_lockstep(idle_timeout_s=5.0)
        text = str(err.value)
        assert text.startswith("sim-robot: /cmd_vel: ") and wrong in text
        assert rmw.type_hash(m.TWIST) in text and "\n" not in text
        assert server.frames == 1  # the first frame, and no step
    finally:
        publisher.undeclare()
        side.close()
        server.close()
        session.close()
