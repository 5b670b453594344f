"""The compact .npz network format: the same network as JSON, validated, atomic."""

import json
import zipfile

import numpy as np
import pytest

from expnet import ExperienceNetwork, Params
from expnet.io.network_file import NetworkFileError, load, network_to_dict, save


def grown(seed=0, frames=400):
    rng = np.random.default_rng(seed)
    net = ExperienceNetwork.pioneer(Params())
    x, y = 160.0, 120.0
    for _ in range(frames):
        x, y = x + rng.normal(0, 12), y + rng.normal(0, 12)
        seen = rng.random() > 0.1
        net.observe({"detected": bool(seen), "x": x if seen else None, "y": y if seen else None,
                     "haptic": bool(rng.random() < 0.05)}, (float(rng.choice([100, -100, 0])), float(rng.choice([0, 5]))))  # fmt: skip
    return net


def test_npz_round_trip_is_the_json_network(tmp_path):
    net = grown()
    save(net, tmp_path / "n.npz")
    save(net, tmp_path / "n.json")
    back = load(tmp_path / "n.npz")
    assert network_to_dict(back) == network_to_dict(net) == network_to_dict(load(tmp_path / "n.json"))
    # the loaded network recognises and grounds as the original does
    frame = ({"detected": True, "x": 150.0, "y": 110.0, "haptic": False}, (100.0, 0.0))
    assert back.observe(*frame) == net.observe(*frame)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary file left


def test_npz_holds_no_pickle(tmp_path):
    save(grown(), tmp_path / "n.npz")
    with np.load(tmp_path / "n.npz", allow_pickle=False) as z:
        assert all(z[k].dtype != object for k in z.files)
        assert json.loads(str(z["meta"]))["schema"] == "expnet/network-v1"


def rewrite(path, **changes):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays.update(changes)
    for k in [k for k, v in changes.items() if v is None]:
        del arrays[k]
    np.savez(path, **arrays)


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda a: {"counts": np.zeros_like(a["counts"])}, "must be >= 1"),
        (lambda a: {"source": a["source"] + 10_000}, "no experience"),
        (lambda a: {"time": -a["time"]}, "must be > 0"),
        (
            lambda a: {"values": np.where(np.isnan(a["values"]), 1.0, a["values"])},
            "must be NaN while its gate is off",
        ),
        (lambda a: {"flags": a["flags"].astype(np.int8)}, "flags must be b-typed"),
        (lambda a: {"motor": a["motor"][:, :1]}, "motor must be f-typed of shape"),
        (lambda a: {"time": None}, "arrays"),
        (lambda a: {"meta": np.array('{"schema": "other"}')}, "unknown schema"),
    ],
)
def test_bad_npz_files_are_refused_in_one_line(tmp_path, change, fragment):
    path = tmp_path / "n.npz"
    save(grown(), path)
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    rewrite(path, **change(arrays))
    with pytest.raises(NetworkFileError) as err:
        load(path)
    assert fragment in str(err.value) and "\n" not in str(err.value)


def test_truncated_and_foreign_npz_files_are_refused(tmp_path):
    path = tmp_path / "n.npz"
    save(grown(), path)
    path.write_bytes(path.read_bytes()[:200])
    with pytest.raises(NetworkFileError, match=r"not a readable \.npz network"):
        load(path)
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("x.txt", "hello")
    with pytest.raises(NetworkFileError):
        load(path)
    with pytest.raises(NetworkFileError, match="no such network file"):
        load(tmp_path / "missing.npz")


def test_a_loaded_network_goes_on_as_the_original_with_its_index_rebuilt(tmp_path, monkeypatch):
    import expnet.core.index as network_module

    monkeypatch.setattr(network_module, "INDEX_FROM", 1)  # the grid index in every group
    net = grown(seed=3, frames=600)
    save(net, tmp_path / "n.npz")
    back = load(tmp_path / "n.npz")  # its grid and pair index are rebuilt on first use
    net.break_chain()  # a loaded network starts a new chain of links; so does the original here
    rng = np.random.default_rng(9)
    for _ in range(300):
        frame = ({"detected": True, "x": float(rng.uniform(0, 320)), "y": float(rng.uniform(0, 240)),
                  "haptic": False}, (100.0, 0.0))  # fmt: skip
        assert back.observe(*frame) == net.observe(*frame)
    assert network_to_dict(back) == network_to_dict(net)
