"""An intent's conflicts as a list shows them: only the intents whose extents come close are
checked exactly, and that finds every one.

The oracle is every pair checked exactly (:func:`service.utm.first_conflict`), on random
squares and windows with touching edges (1 cm apart) among them.
"""

from __future__ import annotations

import numpy as np

from service.flows.airspace_reads import tenant_view
from service.flows.intent_conflicts import conflicts_of
from service.flows.intent_documents import StoredIntent
from service.utm import PRECISION_M, Volume, first_conflict


def _square(x: float, y: float, side: float, start: float, end: float) -> Volume:
    outline = ((x, y), (x + side, y), (x + side, y + side), (x, y + side))
    return Volume(outline, None, 0.0, 50.0, start, end)


def _intents(rng: np.random.Generator, count: int) -> list[StoredIntent]:
    intents = []
    for n in range(count):
        x, y = rng.integers(0, 20, 2) * 10.0  # on a 10 m lattice: many exactly touching
        start = float(rng.integers(0, 10) * 10)
        gap = PRECISION_M * 0.5 if n % 3 == 0 else 0.0  # some just within the precision
        volume = _square(x + gap, y, 10.0, start, start + 20.0)
        owner = "ops" if n % 2 else "other"
        intents.append(StoredIntent(f"i{n:03d}", owner, start, start + 20.0, (volume,)))
    return intents


def test_the_conflicts_a_list_shows_are_those_every_pair_checked_would_find():
    intents = _intents(np.random.default_rng(3), 160)
    view = tenant_view("ops", intents)
    found_any = 0
    for intent in intents:
        shown = {(c.starts_at, c.ends_at, c.intent_id) for c in conflicts_of(intent, view)}
        expected = set()
        for other in (*view.own, *view.others):
            hit = other.intent_id != intent.intent_id and first_conflict(
                intent.airspace, other.airspace
            )
            if hit:
                named = other.intent_id if other.owner == "ops" else None
                expected.add((hit.start_s, hit.end_s, named))
        assert shown == expected
        found_any += len(expected)
    assert found_any > 100  # the sample has conflicts to find
