"""The examples in the public docstrings run and print what they say."""

import doctest
import importlib

import pytest

MODULES = ["slipkit.scm.maps", "slipkit.aslip.maps", "slipkit.control.deadbeat"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0
