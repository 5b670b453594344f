"""Fuzzing the network loader: any damage to a file is refused with a NetworkFileError, never a
traceback of another kind, and never accepted silently when it breaks the schema."""

import json

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from expnet import ExperienceNetwork, NetworkFileError, load, save
from expnet.io.network_file import network_to_dict


def small_network():
    net = ExperienceNetwork.pioneer()
    rng = np.random.default_rng(0)
    for _ in range(40):
        x, y = rng.uniform(0, 320), rng.uniform(0, 240)
        net.observe(
            {"detected": bool(rng.random() < 0.9), "x": x, "y": y, "haptic": bool(rng.random() < 0.1)},
            (100.0, 0.0),
        )
    return net


GOOD = json.dumps(network_to_dict(small_network()))
junk = st.one_of(
    st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False), st.text(max_size=5),
    st.lists(st.integers(), max_size=3), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.just(10**400),
)  # fmt: skip


def paths(obj, prefix=()):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj[:3]):
            yield from paths(v, (*prefix, i))


PATHS = [p for p in paths(json.loads(GOOD)) if p]


def loads_or_refuses(tmp_path, text):
    f = tmp_path / "n.json"
    f.write_text(text) if isinstance(text, str) else f.write_bytes(text)
    try:
        return load(f)
    except NetworkFileError as err:
        assert "\n" not in str(err)
        return None


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(st.integers(0, len(GOOD) - 1))
def test_every_truncation_is_refused(tmp_path, cut):
    assert loads_or_refuses(tmp_path, GOOD[:cut]) is None


@settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(st.binary(max_size=200))
def test_random_bytes_are_refused(tmp_path, data):
    assert loads_or_refuses(tmp_path, data) is None


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(st.sampled_from(PATHS), junk, st.booleans())
def test_a_damaged_field_is_refused_or_harmless(tmp_path, path, value, delete):
    data = json.loads(GOOD)
    obj = data
    for key in path[:-1]:
        obj = obj[key]
    if delete:
        del obj[path[-1]]
    else:
        obj[path[-1]] = value
    net = loads_or_refuses(tmp_path, json.dumps(data))
    if net is not None:  # accepted: then it must be a valid network that saves and loads the same
        save(net, tmp_path / "again.json")
        back = load(tmp_path / "again.json")
        for key, array in net.arrays().items():
            np.testing.assert_array_equal(back.arrays()[key], array)
