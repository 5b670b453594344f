import json

from typer.testing import CliRunner

from expnet.cli import app

runner = CliRunner()


def test_demo_prints_the_network_and_saves_it(tmp_path):
    out = tmp_path / "net.json"
    result = runner.invoke(app, ["demo", "--goals", "3", "--seed", "1", "--save", str(out)])
    assert result.exit_code == 0, result.output
    assert "ExperienceNetwork(" in result.output and "P(goal)" in result.output
    assert json.loads(out.read_text())["schema"] == "expnet/network-v1"


def test_demo_refuses_zero_goals():
    result = runner.invoke(app, ["demo", "--goals", "0"])
    assert result.exit_code == 2
