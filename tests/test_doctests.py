"""The examples in the docstrings run, and show what they say (the API reference prints them)."""

import doctest
import importlib

import pytest

MODULES = [
    "expnet.core.goals",
    "expnet.core.similarity",
    "expnet.core.behaviour",
    "expnet.core.network",
    "expnet.core.planning",
    "expnet.core.params",
    "expnet.io.environment",
    "expnet.report.pairs",
    "expnet.studies.criterion",
    "expnet.studies.diagnostics",
    "expnet.studies.protocol",
    "expnet.studies.results",
]


@pytest.mark.parametrize("name", MODULES)
def test_the_docstring_examples_hold(name):
    module = importlib.import_module(name)
    failed, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert tried > 0, f"{name} has no examples"
    assert failed == 0
