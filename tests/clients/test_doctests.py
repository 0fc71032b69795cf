"""The client modules' docstring examples (pytest's testpaths do not collect clients/)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["clients.exports", "clients.map_results", "clients.replan_stream", "clients.results"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
