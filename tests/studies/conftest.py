"""One tiny reproduce per seed, shared by the tests of this folder, with every checkpoint it wrote."""

import json

import pytest

from expnet.studies import checkpoint
from expnet.studies.reproduce import reproduce
from expnet.studies.setup import Budget

TINY = Budget(runs=2, random_trials=1, trials=1, duration_s=8.0, run_limit_s=40.0)


@pytest.fixture(scope="session")
def tiny_budget():
    return TINY


class Reference:
    def __init__(self, out, results, checkpoints):
        self.out, self.results, self.checkpoints = out, results, checkpoints


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """reference(seed): the uninterrupted tiny run of ``seed`` and the text of each checkpoint."""
    cache = {}

    def get(seed):
        if seed not in cache:
            texts = []
            write = checkpoint.Checkpoints.write

            def recording(self):
                write(self)
                texts.append(self.path.read_text())

            out = tmp_path_factory.mktemp(f"reference-{seed}")
            checkpoint.Checkpoints.write = recording
            try:
                results = reproduce(out, seed=seed, quick=True, budget=TINY)
            finally:
                checkpoint.Checkpoints.write = write
            assert json.loads((out / "results.json").read_text()) == results
            cache[seed] = Reference(out, results, texts)
        return cache[seed]

    return get
