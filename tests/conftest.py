from __future__ import annotations

import json
import os

import pytest

# The tests never open a window; MuJoCo's optional renderer, when asked for, renders off-screen.
os.environ.setdefault("MUJOCO_GL", "egl")


def tiny():
    from expnet.studies.setup import Budget

    return Budget(runs=2, random_trials=1, trials=1, duration_s=8.0, run_limit_s=40.0)


class Reference:
    """An uninterrupted tiny reproduce: its folder, results and the text of every checkpoint written."""

    def __init__(self, out, results, checkpoints):
        self.out, self.results, self.checkpoints = out, results, checkpoints


@pytest.fixture(scope="session")
def tiny_budget():
    return tiny()


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """reference(seed): one tiny reproduce per seed, shared by the studies, checkpoint and sweep tests."""
    from expnet.studies import engine
    from expnet.studies.reproduce import reproduce

    cache = {}

    def get(seed):
        if seed not in cache:
            texts = []
            write = engine.Checkpoint.write

            def recording(self):
                write(self)
                texts.append(self.path.read_text())

            out = tmp_path_factory.mktemp(f"reference-{seed}")
            engine.Checkpoint.write = recording
            try:
                results = reproduce(out, seed=seed, quick=True, budget=tiny())
            finally:
                engine.Checkpoint.write = write
            assert json.loads((out / "results.json").read_text()) == results
            cache[seed] = Reference(out, results, texts)
        return cache[seed]

    return get
