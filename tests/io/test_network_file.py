import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

import expnet
from expnet import ExperienceNetwork, NetworkFileError, Params, load, save
from expnet.synthetic.world import ToyWorld


def grown(seed=0, frames=600):
    rng = np.random.default_rng(seed)
    net = ExperienceNetwork.pioneer(Params(failure_time=321.0))
    world = ToyWorld(rng)
    world.place()
    actions = Params().actions
    s, m = world.sense(), (0.0, 0.0)
    action = actions[0]
    for frame in range(frames):
        if frame % 20 == 0:
            action = actions[rng.integers(4)]
        net.observe(s, m)
        if not s["detected"] or s["haptic"]:
            world.place()
            net.break_chain()
            s, m = world.sense(), (0.0, 0.0)
            continue
        s, m = world.step(*action)
    return net


def test_round_trip_is_exact(tmp_path):
    net = grown()
    assert net.n_experiences > 5 and net.n_links > 5
    save(net, tmp_path / "n.json")
    back = load(tmp_path / "n.json")
    assert back.params == net.params and back.sensor == net.sensor and back.motor == net.motor
    for key, value in net.arrays().items():
        np.testing.assert_array_equal(back.arrays()[key], value, err_msg=key)
    g = expnet.goal(haptic=True)
    np.testing.assert_array_equal(expnet.plan(back, g).time, expnet.plan(net, g).time)


def test_loaded_network_keeps_growing(tmp_path):
    net = grown()
    save(net, tmp_path / "n.json")
    back = load(tmp_path / "n.json")
    x = net.features(1)
    sensation = dict(x)
    assert back.observe(sensation, (0.0, 0.0)) == net.observe(sensation, (0.0, 0.0))


def write(tmp_path, data):
    f = tmp_path / "bad.json"
    f.write_text(data if isinstance(data, str) else json.dumps(data))
    return f


def good():
    net = grown(frames=300)
    net.observe({"detected": False, "x": 0.0, "y": 0.0, "haptic": False}, (0.0, 0.0))
    return expnet.io.network_file.network_to_dict(net)


def mutate(path, value):
    d = good()
    obj = d
    for key in path[:-1]:
        obj = obj[key]
    if value is KeyError:
        del obj[path[-1]]
    else:
        obj[path[-1]] = value
    return d


@pytest.mark.parametrize(
    ("data", "fragment"),
    [
        (lambda: "", "not valid JSON"),
        (lambda: json.dumps(good())[:-40], "truncated"),
        (lambda: "[1, 2]", "expected an object"),
        (lambda: mutate(["schema"], "expnet/network-v9"), "unknown schema 'expnet/network-v9'"),
        (lambda: mutate(["links"], KeyError), "missing field 'links'"),
        (lambda: mutate(["experiences", 0, "count"], "3"), "experiences[0].count: must be an integer"),
        (
            lambda: mutate(["experiences", 0, "count"], 0),
            "experiences[0].count: must be an integer in [1, 2^62)",
        ),
        (lambda: mutate(["experiences", 1, "id"], 7), "experiences[1].id: must be 1"),
        (
            lambda: mutate(["experiences", 0, "features", "haptic"], "no"),
            "features.haptic: must be true or false",
        ),
        (lambda: mutate(["experiences", 0, "features", "colour"], 1), "unknown element 'colour'"),
        (lambda: mutate(["links", 0, "target"], 10**6), "links[0].target: no experience 1000000"),
        (lambda: mutate(["links", 0, "motor"], [1.0]), "links[0].motor: must have 2 numbers"),
        (lambda: mutate(["links", 0, "time"], -2), "links[0]"),
        (lambda: mutate(["links", 0, "motor"], ["a", 0]), "links[0].motor[0]: must be a finite number"),
        (lambda: mutate(["params", "experience_prior"], 7), "'experience_prior' must lie in [0, 1]"),
        (
            lambda: re.sub(r'"time": [0-9.]+', '"time": NaN', json.dumps(good()), count=1),
            "non-finite number NaN",
        ),
    ],
)
def test_corrupt_files_give_one_clear_error(tmp_path, data, fragment):
    f = write(tmp_path, data())
    with pytest.raises(NetworkFileError) as err:
        load(f)
    message = str(err.value)
    assert fragment in message, message
    assert "\n" not in message and str(f) in message


def test_gated_values_must_be_null_exactly_when_the_gate_is_off(tmp_path):
    d = good()
    undetected = next(e for e in d["experiences"] if not e["features"]["detected"])
    undetected["features"]["x"] = 5.0
    with pytest.raises(NetworkFileError, match="must be null while 'detected' is off"):
        load(write(tmp_path, d))
    detected = next(e for e in good()["experiences"] if e["features"]["detected"])
    d = good()
    d["experiences"][detected["id"]]["features"]["x"] = None
    with pytest.raises(NetworkFileError, match="null while 'detected' is on"):
        load(write(tmp_path, d))


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(NetworkFileError, match="no such network file"):
        load(tmp_path / "none.json")
    with pytest.raises(NetworkFileError, match="is a folder"):
        load(tmp_path)


def test_save_is_atomic_a_crash_leaves_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "n.json"
    save(grown(frames=50), path)
    before = path.read_bytes()

    def crash(*args):
        raise OSError("disk vanished")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(OSError, match="disk vanished"):
        save(grown(frames=400), path)
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["n.json"]  # no temporary file left behind


def test_file_holds_no_nan_and_is_plain_json(tmp_path):
    save(grown(), tmp_path / "n.json")
    text = (tmp_path / "n.json").read_text()
    assert "NaN" not in text
    assert json.loads(text)["schema"] == "expnet/network-v1"
    assert not any(isinstance(v, float) and math.isnan(v) for v in expnet.Params().to_dict().values())


def test_unwritable_folder_is_one_clear_error(tmp_path):
    with pytest.raises(expnet.ExpnetError, match=r"cannot write .*nowhere.*n\.json: No such file"):
        save(grown(frames=20), tmp_path / "nowhere" / "n.json")


def test_saved_files_get_ordinary_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        save(grown(frames=20), tmp_path / "n.json")
    finally:
        os.umask(umask)
    assert (tmp_path / "n.json").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_a_runs_params_replace_the_saved_ones_everywhere(tmp_path, suffix):
    # one run, one set of Params: the loaded network plans with the run's, not the file's
    net = grown()
    save(net, tmp_path / f"n{suffix}")
    run = Params.from_toml(Path(__file__).parents[2] / "examples" / "literal.toml")
    back = load(tmp_path / f"n{suffix}", run)
    assert net.params.failure_time == 321.0 and net.params.unseen_outcomes == 1.0
    assert back.params == run and back.params.unseen_outcomes == 0.0
    assert back.n_experiences == net.n_experiences and back.n_links == net.n_links
    assert load(tmp_path / f"n{suffix}").params == net.params  # without: the saved ones


def test_a_runs_params_with_other_variances_are_refused(tmp_path):
    save(grown(), tmp_path / "n.json")
    with pytest.raises(NetworkFileError, match=r"x's variance 2000, .* position_variance = 500"):
        load(tmp_path / "n.json", Params(position_variance=500.0))
