"""The examples in the docstrings of cpsat run as written."""

from __future__ import annotations

import doctest
from importlib import import_module

import pytest


@pytest.mark.parametrize("name", ["cpsat.time", "cpsat.model", "cpsat.jobshop", "cpsat.solve"])
def test_docstring_examples(name: str) -> None:
    result = doctest.testmod(import_module(name))
    assert result.attempted > 0
    assert result.failed == 0
