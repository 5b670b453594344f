"""Fuzzing the results and checkpoint loaders: damage is refused with one line naming the field, never
a traceback, and never accepted unless the file is still of the right shape and types."""

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from expnet.core.errors import ExpnetError
from expnet.core.params import ADDED
from expnet.studies.engine import Call
from expnet.studies.reproduce import load_checkpoint
from expnet.studies.results import check_results
from expnet.studies.setup import Budget
from expnet.studies.study1 import run_study1

junk = st.one_of(
    st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=False), st.just(float("nan")),
    st.text(max_size=5), st.lists(st.integers(), max_size=3), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.just(10**400), st.just(-(10**30)),
)  # fmt: skip
FUZZ = settings(max_examples=250, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))


def paths(obj, prefix=(), lists=3):
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from paths(v, (*prefix, k), lists)
    elif isinstance(obj, list):
        for i, v in enumerate(obj[:lists]):
            yield from paths(v, (*prefix, i), lists)


def damage(data, path, value, delete):
    """Delete the field at ``path`` or set it to ``value``; returns the value it had."""
    obj = data
    for key in path[:-1]:
        obj = obj[key]
    old = obj[path[-1]]
    if delete:
        del obj[path[-1]]
    else:
        obj[path[-1]] = value
    return old


def same_kind(old, new):
    """Whether a replaced value is still of the kind the file had there (a number for a number...)."""

    def kind(v):
        if isinstance(v, bool):
            return "bool"
        if isinstance(v, (int, float)):
            return "number"
        return type(v).__name__

    return kind(old) == kind(new) and not (isinstance(new, float) and new != new)


def refused(fn):
    try:
        fn()
    except ExpnetError as err:
        assert "\n" not in str(err)
        return True
    return False


@pytest.fixture(scope="module")
def results(reference):
    return reference(3).results


@FUZZ
@given(data=st.data(), value=junk, delete=st.booleans())
def test_damaged_results_are_refused(results, data, value, delete):
    doc = json.loads(json.dumps(results))
    path = data.draw(st.sampled_from([p for p in paths(doc) if p]))
    old = damage(doc, path, value, delete)
    if not refused(lambda: check_results(doc)):
        optional = path == ("bounds",) or path == ("environment",)  # since 0.5 and 0.8
        optional |= path[:2] == ("environment", "packages") and len(path) == 3  # not every one is installed
        optional |= path == ("environment", "simulator")  # since 0.15
        optional |= len(path) == 2 and path[0] == "params" and path[1] in ADDED  # since 0.15: read as before
        optional |= path[-1] == "collisions_counted"  # since 0.15: before it, every front contact
        assert not delete or optional, f"deleting {path} was accepted"
        if delete:  # an optional field left out: no value was written to compare
            return
        nullable = path[-1] == "nearest_edge_share"  # null where no edge experience has an action
        assert same_kind(old, value) or (old is None) == (value is None) or (nullable and value is None), (
            f"{path}: {old!r} → {value!r}"
        )


@pytest.fixture(scope="module")
def checkpoint_after_run_1(reference):
    return reference(3).checkpoints[1]


NULLABLE = {"experience", "decision", "link", "view"}


@FUZZ
@given(data=st.data(), value=junk, delete=st.booleans())
def test_damaged_checkpoints_are_refused(checkpoint_after_run_1, tmp_path_factory, data, value, delete):
    doc = json.loads(checkpoint_after_run_1)
    live = ("parts", "study 1")
    candidates = [p for p in paths(doc, lists=2) if p and p != live]
    path = data.draw(st.sampled_from(candidates))
    old = damage(doc, path, value, delete)
    out = tmp_path_factory.mktemp("ck")
    (out / "checkpoint.json").write_text(json.dumps(doc))

    def restore():
        ck, seed, _, params, budget = load_checkpoint(out)
        one_run = Budget(**{**budget.to_dict(), "runs": 1})  # study 1 is then complete: restore only
        ck.stage("study 1", lambda state, _: run_study1(Call(seed, params, one_run, state=state)))

    if not refused(restore):
        where = [k for k in path if isinstance(k, str)]
        # a parameter left out takes its default; an exploration count left out reads as 0
        assert not delete or "params" in where or "started" in where, f"deleting {path} was accepted"
        if not delete:
            nullable = where[-1] in NULLABLE
            assert same_kind(old, value) or (nullable and (old is None or value is None)), (
                f"{path}: {old!r} → {value!r} was accepted"
            )
