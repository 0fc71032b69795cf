"""The service modules' docstring examples (pytest's testpaths do not collect service/)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "service.cache",
    "service.handlers",
    "service.maps",
    "service.openapi_problems",
    "service.problems",
    "service.settings",
    "service.store.sqlite_store",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
