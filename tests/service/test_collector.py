"""The cyclic collector as the service runs it: full collections rarer, every pause counted.

The oracles are CPython's own: ``gc.get_threshold`` and collections made by hand.
"""

from __future__ import annotations

import gc
import sys

import pytest

from service.app.collector import CollectorPauses, collector_thresholds


def _samples(pauses: CollectorPauses) -> dict[tuple[str, str], float]:
    return {
        (family.name, sample.labels["generation"]): sample.value
        for family in pauses.collect()
        for sample in family.samples
        if not sample.name.endswith("_created")
    }


def test_a_collection_made_while_started_is_counted_and_timed_and_not_after_stop():
    pauses = CollectorPauses()
    pauses.start()
    try:
        gc.collect(2)
        gc.collect(2)
    finally:
        pauses.stop()
    counted = pauses.counts[2]
    assert counted >= 2 and pauses.seconds[2] > 0.0
    assert 0.0 < pauses.longest_s[2] <= pauses.seconds[2]
    gc.collect(2)
    assert pauses.counts[2] == counted  # stopped: the hook is gone
    samples = _samples(pauses)
    assert samples[("skyroute_gc_collections", "2")] == counted
    assert samples[("skyroute_gc_pause_seconds", "2")] == pauses.seconds[2]
    assert samples[("skyroute_gc_longest_pause_seconds", "2")] == pauses.longest_s[2]


def test_the_thresholds_keep_the_young_generations_and_space_the_full_ones():
    young, middle, _ = gc.get_threshold()
    assert collector_thresholds(250) == (young, middle, 250)


def test_the_app_spaces_full_collections_while_it_runs_and_gives_them_back(make_client):
    before = gc.get_threshold()
    with make_client(gc_full_collection_every=321) as client:
        assert gc.get_threshold()[2] == 321
        gc.collect(2)
        text = client.get("/metrics").text
        line = next(
            row
            for row in text.splitlines()
            if row.startswith('skyroute_gc_collections_total{generation="2"}')
        )
        assert float(line.split()[-1]) >= 1
    assert gc.get_threshold() == before


def test_the_app_shortens_the_interpreters_switch_interval_while_it_runs(make_client):
    before = sys.getswitchinterval()
    with make_client(gil_switch_interval_ms=0.25):
        assert sys.getswitchinterval() == pytest.approx(0.00025)
    assert sys.getswitchinterval() == before
