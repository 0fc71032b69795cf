"""Fixtures of every test folder: tests/ and the planner's own planner/tests/.

The run's own state folder, the benchmark data (skips when absent) and the numba kernels
compiled first.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from bench.common.datasets import data_root

# Every app this test run builds, and every uvicorn it starts (they inherit the environment),
# keeps its embedded state in this run's own folder: never in the machine-wide default, where
# other runs and servers would share (and race for) one SQLite file.
_STATE_DIR = tempfile.TemporaryDirectory(prefix="skyroute-test-state-")
os.environ["SKYROUTE_STATE_DIR"] = _STATE_DIR.name


@pytest.fixture(scope="session")
def bench_data() -> Path:
    """The shared benchmark data folder; the test skips with the reason when it is absent."""
    root = data_root()
    if root is None:
        pytest.skip(
            "benchmark data not found: put the shared data at ../shared/benchmarks "
            "or set SKYROUTE_BENCH_DATA"
        )
    return root


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """Compile (or load) every numba kernel once, before any test, outside any deadline.

    On a cold numba cache (a fresh clone) compiling takes minutes on a loaded machine; done
    here first, it fills the cache that every uvicorn the tests start then loads in seconds,
    so no server's warm-up runs into the fixtures' wait for ``/readyz``.
    """
    import planner

    planner.warm_up()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Give each schemathesis item its operation in its node id (``test[POST /v1/plan]``).

    schemathesis names its items so but leaves them all the test function's node id, and
    pytest-xdist keeps one item per node id: the other operations would silently not run.
    """
    for item in items:
        label = getattr(item, "operation_label", None)
        if label and not item.nodeid.endswith("]"):
            _rename(item, f"{item.nodeid}[{label}]")


def _rename(item: pytest.Item, nodeid: str) -> None:
    ident = getattr(item, "_id", None)
    if ident is not None and hasattr(type(ident), "parse"):
        item._id = type(ident).parse(nodeid)  # pytest 9: a structured NodeId
    else:
        item._nodeid = nodeid  # pytest 8: the string
