import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from expnet import ExperienceNetwork, save
from expnet.cli import app
from expnet.studies.results import read_results

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_demo_prints_the_network_and_saves_it(tmp_path):
    out = tmp_path / "net.json"
    result = invoke("demo", "--goals", 3, "--seed", 1, "--save", out)
    assert result.exit_code == 0, result.output
    assert "ExperienceNetwork(" in result.output and "P(goal)" in result.output
    assert json.loads(out.read_text())["schema"] == "expnet/network-v1"


@pytest.fixture
def network_file(tmp_path):
    net = ExperienceNetwork.pioneer()
    for y in (20.0, 80.0, 140.0, 200.0):
        net.observe({"detected": True, "x": 160.0, "y": y, "haptic": y > 150}, (100.0, 0.0))
    path = tmp_path / "net.json"
    save(net, path)
    return path


def test_show_draws_figure_5(tmp_path, network_file):
    png = tmp_path / "net.png"
    result = invoke("show", network_file, "--out", png, "--goal", "box:160,140,20")
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_study_1_writes_results(tmp_path):
    result = invoke(
        "study",
        1,
        "--runs",
        1,
        "--trials",
        1,
        "--time-limit",
        5,
        "--out",
        tmp_path,
        "--save-network",
        tmp_path / "n.json",
    )
    assert result.exit_code == 0, result.output
    data = read_results(tmp_path / "results.json")  # the project's own loader accepts it
    assert data["schema"] == "expnet/study-v1" and data["study"] == 1
    assert len(data["study1"]["runs"]) == 1 and (tmp_path / "n.json").exists()


def one_line_error(args, fragment):
    """The real console command: exit status 2, nothing on stdout, one line on stderr naming the fault."""
    command = [str(Path(sys.executable).parent / "expnet"), *(str(a) for a in args)]
    out = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out
    lines = out.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("expnet: error: "), out.stderr
    assert fragment in lines[0], lines[0]
    assert out.stdout == "", out.stdout


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("demo", "--goals", 0), "--goals"),
        (("study", 4), "unknown study 4; expected 1, 2, 3 or two-objects"),
        (
            ("study", "two-objects", "--network", "n.json"),
            "--network is not an option of the two-object study",
        ),
        (("study", "two-objects", "--trials", 2), "--trials is not an option of the two-object study"),
        (("study", 2), "give --network FILE"),
        (("study", 1, "--runs", -1), "--runs"),
        (("study", 2, "--network", "/nonexistent/net.json"), "no such network file"),
        (("show", "/nonexistent/net.json", "--out", "x.png"), "no such network file"),
        (("reproduce", "--params", "/nonexistent/p.toml"), "no such parameter file"),
        (("reproduce", "--seed", "abc"), "Invalid value for '--seed'"),
        (("reproduce", "--bogus"), "No such option: --bogus"),
        (("reproduce", "--resume", "/nonexistent/run"), "--resume /nonexistent/run: no such folder"),
        (("reproduce", "--resume", "/tmp", "--seed", 2, "--quick"), "drop --seed, --quick"),
        (("study", 3, "--trials", 0), "--trials"),
        (("study", 1, "--duration", -5), "--duration"),
        (("sweep", "--seeds", "5-2"), "runs backwards"),
        (("sweep", "--two-objects", "--peers", "dqn"), "--peers 'dqn': the two-object study runs gcdqn only"),
        (("sweep", "--two-objects", "--trials", 2), "--trials is not an option of --two-objects"),
        (("study", 1, "--peers", "gcdqn"), "--peers is an option of the two-object study only"),
        (("frobnicate",), "No such command"),
        (("run", "--robot", "turtle"), "--robot 'turtle': expected 'sim' or 'ros2'"),
        (("run", "--goal", "box:1,2"), "expected box:X,Y,HALF"),
        (("run", "--goal", "purple"), "expected 'haptic', 'undetected' or 'box:X,Y,HALF'"),
        (("run", "--max-speed", "fast"), "--max-speed 'fast': expected V,W"),
        (("run", "--max-speed", "100,-5"), "both speeds must be finite and > 0"),
        (("run", "--network", "/nonexistent/net.json"), "no such network file"),
        (("run", "--save-network", "/nonexistent/dir/n.json"), "folder /nonexistent/dir does not exist"),
        (("run", "--scene", "moon"), "--scene 'moon'"),
        (("run", "--robot", "ros2", "--robot-config", "/nonexistent/robot.toml"), "no such file"),
        (("sim-robot", "--scene", "moon"), "--scene 'moon'"),
        (("study", 2, "--network", "/nonexistent/n.json", "--goal", "haptic"), "expected box:X,Y,HALF"),
        (("study", 1, "--goal", "box:1,2,3"), "--goal is study 2's"),
        (("study", 2, "--goal", "box:1,2,0"), "HALF > 0"),
        (("run", "--record", "run.txt"), "--record run.txt: must be a .rrd file"),
        (("run", "--video", "run.avi"), "--video run.avi: must be a .mp4 file"),
        (("reproduce", "--record", "/nonexistent/dir/x.rrd"), "folder /nonexistent/dir does not exist"),
        (("study", 1, "--video", "/nonexistent/dir/x.mp4"), "folder /nonexistent/dir does not exist"),
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(args, fragment):
    one_line_error(args, fragment)


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    one_line_error(("reproduce", "--quick", "--out", blocker), "is not a folder")
    one_line_error(("reproduce", "--quick", "--out", blocker / "sub"), "cannot create --out")
    one_line_error(("sweep", "--quick", "--out", blocker / "sub"), "cannot create --out")


def test_resume_without_a_checkpoint(tmp_path):
    one_line_error(("reproduce", "--resume", tmp_path), "no checkpoint.json to resume from")


def test_show_refuses_a_bad_goal(tmp_path, network_file):
    one_line_error(
        ("show", network_file, "--out", tmp_path / "a.png", "--goal", "box:1,2"), "expected box:X,Y,HALF"
    )
    one_line_error(("show", network_file, "--out", tmp_path / "a.jpg"), "must be a .png")


def test_robot_config_faults_are_one_line(tmp_path):
    bad = tmp_path / "robot.toml"
    for text, fragment in (
        ("[topics]\nimage = {name = 'cam', type = 'sensor_msgs/msg/PointCloud2'}", "topics.image.type"),
        ("[topics]\nsonar = 'sonar'", "unknown topic role 'sonar'"),
        ("stale_s = -1", "stale_s must be a number > 0"),
        ("colour = 'blue'", "unknown key 'colour'"),
        ("endpoints = 'tcp/127.0.0.1:1'", "endpoints must be a list"),
        ("limits = [1200]", "limits must be [mm/s, deg/s]"),
        ("[topics", "robot config"),
    ):
        bad.write_text(text)
        one_line_error(("run", "--robot", "ros2", "--robot-config", bad), fragment)


def test_reproduce_help_shows_its_defaults_through_the_console_command():
    # rich would read "[default: 0]" as markup and drop it: the help text escapes it
    expnet = Path(sys.executable).parent / "expnet"
    out = subprocess.run(
        [str(expnet), "reproduce", "--help"], capture_output=True, text=True, timeout=60,
        env={"COLUMNS": "200", "PATH": str(expnet.parent), "TERM": "dumb"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    text = " ".join(out.stdout.split())
    assert "Seed of every random generator of the run [default: 0]." in text
    assert "figures and report.md [default: results]." in text


def test_version_prints_the_packages_version():
    from expnet import __version__

    result = invoke("--version")
    assert result.exit_code == 0 and result.output.strip() == f"expnet {__version__}"


@pytest.mark.parametrize(
    ("files", "command", "held"),
    [
        ({"results.json": {"schema": "expnet/results-v1"}}, ("study", 1, "--runs", 1), "expnet reproduce"),
        ({"sweep.json": {"schema": "expnet/sweep-v1"}}, ("study", 1, "--runs", 1), "expnet sweep"),
        ({"results.json": {"schema": "expnet/study-v1"}}, ("reproduce", "--quick"), "expnet study"),
        ({"peers.json": {"schema": "expnet/peers-v1"}}, ("reproduce", "--quick"), "expnet peers"),
    ],
)
def test_a_command_refuses_a_folder_holding_another_commands_results(tmp_path, files, command, held):
    for name, doc in files.items():
        (tmp_path / name).write_text(json.dumps(doc))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    one_line_error((*command, "--out", tmp_path), f"holds {held}'s results")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # nothing touched
