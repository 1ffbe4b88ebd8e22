"""The Examples sections of rotorfmu.linear's docstrings run and give what they show."""

import doctest
import importlib

import pytest

MODULES = [
    "trim",
    "linearize",
    "analysis",
    "se3_closed_loop",
    "controller",
    "estimation",
    "integral",
    "sweep",
    "transfer",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f"rotorfmu.linear.{name}")
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
