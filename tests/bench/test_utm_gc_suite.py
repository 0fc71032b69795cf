"""The collector bench counts what decoded intents leave tracked, and times a full collection."""

from __future__ import annotations

import pytest

from bench.common.datasets import data_root
from bench.suites import utm_gc

pytestmark = pytest.mark.skipif(
    data_root() is None, reason="needs ../shared/benchmarks (the Hamburg footprints)"
)


def test_three_intents_leave_their_volumes_and_shapes_tracked():
    added, before_ms, after_ms = utm_gc.measure("sqlite", 3)
    assert added["StoredIntent"] == 3  # each decoded once, kept by the read cache
    assert added["Volume"] >= 3 and added["Polygon"] >= added["Volume"]
    assert before_ms >= 0 and after_ms >= 0
