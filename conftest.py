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


def pytest_configure(config: pytest.Config) -> None:
    """Under pytest-xdist, the controller fills numba's cache once, before the workers start.

    Each worker would otherwise compile every kernel itself on a fresh clone: the same minutes
    of work twice over on two cores. Here two child processes share the compile (as the
    service's own warm-up does), and each worker then only loads the kernels.
    """
    is_worker = hasattr(config, "workerinput")
    if not is_worker and getattr(config.option, "numprocesses", None) and not _collect_only(config):
        import planner

        planner.warm_up(processes=2)


def _collect_only(config: pytest.Config) -> bool:
    return bool(config.option.collectonly or getattr(config.option, "help", False))


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """Compile (or load) every numba kernel once, before any test, outside any deadline.

    On a cold numba cache (a fresh clone) compiling takes minutes on a loaded machine; done
    here first, it fills the cache that every uvicorn the tests start then loads in seconds,
    so no server's warm-up runs into the fixtures' wait for ``/readyz``.
    """
    import planner

    planner.warm_up()


# The files that take longest (a minute or more on one worker) run first, so that the two
# workers of pytest-xdist finish together instead of one waiting for the other's last file.
LONGEST_FIRST = ("tests/service/test_schema_properties.py", "tests/bench/test_taut_ab.py")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The longest files first; each schemathesis item gets its operation in its node id.

    schemathesis names its items ``test[POST /v1/plan]`` but leaves them all the test
    function's node id, and pytest-xdist keeps one item per node id: the other operations
    would silently not run.
    """
    for item in items:
        label = getattr(item, "operation_label", None)
        if label and not item.nodeid.endswith("]"):
            _rename(item, f"{item.nodeid}[{label}]")
    items.sort(key=lambda item: item.nodeid.split("::")[0] not in LONGEST_FIRST)


def _rename(item: pytest.Item, nodeid: str) -> None:
    ident = getattr(item, "_id", None)
    if ident is not None and hasattr(type(ident), "parse"):
        item._id = type(ident).parse(nodeid)  # pytest 9: a structured NodeId
    else:
        item._nodeid = nodeid  # pytest 8: the string
