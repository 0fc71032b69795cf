"""Every clients and service module's docstring examples, one test per module.

pytest's testpaths collect neither clients/ nor service/, so their examples run here.

The modules are found by walking the package, so a new module's examples run without editing
this file. planner/ and bench/ examples are collected by ``--doctest-modules`` instead (they are
in testpaths), so they are not run here a second time.
"""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import pkgutil
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGES = ("clients", "service")
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _raise(name: str) -> None:
    # walk_packages would otherwise skip a package that fails to import, and its modules with it.
    raise ImportError(f"cannot walk {name}")


def _module_names(package: str) -> Iterator[str]:
    """The package and every module under it, walked (not listed by hand)."""
    yield package
    path = importlib.import_module(package).__path__
    for info in pkgutil.walk_packages(path, f"{package}.", onerror=_raise):
        yield info.name


def _has_examples(name: str) -> bool:
    """Whether the module's source holds a ``>>>`` prompt (read, not imported)."""
    spec = importlib.util.find_spec(name)
    assert spec is not None and spec.origin is not None, name
    return ">>>" in Path(spec.origin).read_text(encoding="utf-8")


MODULES = [name for package in PACKAGES for name in _module_names(package) if _has_examples(name)]


def test_the_walk_finds_modules_in_subpackages():
    assert {"clients.errors", "clients.cli.table", "clients.picture.geometry"} <= set(MODULES)
    assert {"service.exports.formats", "service.store.sqlite_store"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    tests = doctest.DocTestFinder().find(module)
    assert any(test.examples for test in tests), f"{name} has '>>>' that doctest does not find"
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report: list[str] = []
    for test in tests:
        runner.run(test, out=report.append)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "".join(report)
    if result.attempted == 0:
        pytest.skip(f"every example in {name} skips itself (+SKIP)")
