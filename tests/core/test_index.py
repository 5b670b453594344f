"""Recognition through the grid index finds exactly what the linear scan finds (Eq. 1, its prior,
gating, ties, kept-apart goals), on random streams in 2 and 4 continuous dimensions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import expnet.core.index as network_module
from expnet import ExperienceNetwork, Params, goal_box
from expnet.core.spec import Continuous, MotorSpec, SensorSpec

MOTOR = MotorSpec((Continuous("v", 750.0), Continuous("w", 1.5)))


def spec(dims: int) -> SensorSpec:
    names = "xyzu"[:dims]
    return SensorSpec(flags=("seen", "touch"),
                      continuous=tuple(Continuous(n, 2000.0 if n in "xy" else 500.0, gate="seen") for n in names))  # fmt: skip


def stream(seed: int, dims: int, frames: int):
    """Sensations that wander and jump, on a lattice (so exact ties happen) and off it."""
    rng = np.random.default_rng(seed)
    here = rng.uniform(0, 300, dims)
    for _ in range(frames):
        if rng.random() < 0.05:
            here = rng.uniform(0, 300, dims)
        here = here + rng.normal(0, 8, dims)
        values = np.round(here / 5) * 5 if rng.random() < 0.3 else here  # lattice points: ties
        seen = rng.random() > 0.05
        sensation = {"seen": bool(seen), "touch": bool(rng.random() < 0.1)}
        sensation.update({n: float(v) if seen else None for n, v in zip("xyzu"[:dims], values, strict=False)})
        yield sensation, (float(rng.choice([100.0, -100.0, 0.0])), float(rng.choice([0.0, 5.0, -5.0])))


def run(seed, dims, frames, prior, separate, index_from, monkeypatch):
    monkeypatch.setattr(network_module, "INDEX_FROM", index_from)
    net = ExperienceNetwork(spec(dims), MOTOR, Params(recognition_prior=prior))
    target = goal_box(150, 150, 15, flag="seen") if separate else None
    ids = [net.observe(s, m, separate=target) for s, m in stream(seed, dims, frames)]
    return ids, {k: v.copy() for k, v in net.arrays().items()}


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), dims=st.sampled_from([2, 4]), prior=st.sampled_from(["uniform", "transition"]),
       separate=st.booleans())  # fmt: skip
def test_the_index_gives_the_linear_scans_experience_every_frame(seed, dims, prior, separate):
    with pytest.MonkeyPatch.context() as mp:
        scanned = run(seed, dims, 600, prior, separate, 10**9, mp)  # never indexed
        indexed = run(seed, dims, 600, prior, separate, 1, mp)  # indexed from the first experience
    assert scanned[0] == indexed[0]
    for key, value in scanned[1].items():
        np.testing.assert_array_equal(value, indexed[1][key], err_msg=key)


def test_the_index_is_used_and_moves_consolidated_experiences(monkeypatch):
    monkeypatch.setattr(network_module, "INDEX_FROM", 1)
    net = ExperienceNetwork(spec(2), MOTOR, Params())
    for s, m in stream(7, 2, 2000):
        net.observe(s, m)
    group = net._groups[(True, False)]
    assert group.indexed and group.ids.size > 20
    for slot in range(group.ids.size):  # every experience sits in the cell of its current centre
        code = int(group.codes_of(group.cells_of(group.centres.view[slot])))
        assert slot in group._cells[code] and group._codes.view[slot] == code
    assert sum(len(c) for c in group._cells.values()) == group.ids.size


def test_cells_that_share_a_code_only_add_candidates(monkeypatch):
    """Every cell folded to one code (the worst collision): one bucket holds every experience, and
    recognition still finds what the scan finds."""
    scanned = run(11, 2, 600, "transition", False, 10**9, monkeypatch)
    real = network_module.Group.__init__

    def colliding(self, *args, **kwargs):
        real(self, *args, **kwargs)
        self._mix = np.zeros_like(self._mix)

    monkeypatch.setattr(network_module.Group, "__init__", colliding)
    indexed = run(11, 2, 600, "transition", False, 1, monkeypatch)
    assert scanned[0] == indexed[0]
