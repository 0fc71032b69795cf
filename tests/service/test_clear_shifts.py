"""The least delay after which a flight's volumes clear the airspace, against windows by hand."""

from __future__ import annotations

import pytest

from service.flows.clear_shifts import earliest_clear_shift, refusers_of
from service.flows.intent_documents import StoredIntent
from service.utm import Volume

SQUARE = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
APART = tuple((x + 50.0, y) for x, y in SQUARE)  # 40 m away: never meets SQUARE


def _intent(name, windows, outline=SQUARE, priority=0):
    volumes = tuple(Volume(outline, None, 0.0, 50.0, start, end) for start, end in windows)
    return StoredIntent(
        name, "ops", volumes[0].start_s, volumes[-1].end_s, volumes, None, priority=priority
    )


MINE = (Volume(SQUARE, None, 20.0, 40.0, 0.0, 10.0),)


def test_no_delay_where_nothing_meets():
    assert earliest_clear_shift(MINE, [_intent("far", [(0, 100)], APART)], 600.0) == 0.0


def test_the_delay_moves_past_each_window_it_falls_in_and_stops_at_the_first_gap():
    # [5, 20] is met at once: 1 ms past its end, the 10 s window [20.001, 30.001] fits the gap
    # before [30.01, 40]
    fits = _intent("a", [(5, 20), (30.01, 40)])
    assert earliest_clear_shift(MINE, [fits], 600.0) == pytest.approx(20.001, abs=1e-9)
    # a gap of exactly 10 s is not enough (the delay stays 1 ms past an end): past [30, 40]
    exact = _intent("a", [(5, 20), (30, 40)])
    assert earliest_clear_shift(MINE, [exact], 600.0) == pytest.approx(40.001, abs=1e-9)
    # with [25, 40] of another intent, 20.001 is still inside one: past its end
    overlapping = [_intent("a", [(5, 20)]), _intent("b", [(25, 40)])]
    assert earliest_clear_shift(MINE, overlapping, 600.0) == pytest.approx(40.001, abs=1e-9)
    # gaps of 5 s and 8 s are too short for a 10 s window: [5, 20], [25, 30], [38, 60] -> 60
    gaps = _intent("c", [(5, 20), (25, 30), (38, 60)])
    assert earliest_clear_shift(MINE, [gaps], 600.0) == pytest.approx(60.001, abs=1e-9)


def test_a_delay_past_the_bound_is_none():
    assert earliest_clear_shift(MINE, [_intent("a", [(0, 700)])], 600.0) is None


def test_only_intents_of_equal_or_higher_priority_refuse():
    low, equal, high = (_intent(n, [(0, 1)], priority=p) for n, p in (("l", 1), ("e", 2), ("h", 3)))
    assert [i.intent_id for i in refusers_of([low, equal, high], 2)] == ["e", "h"]
