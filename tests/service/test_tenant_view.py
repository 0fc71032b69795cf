"""A tenant's view labels another tenant's intent by its place among the others."""

from __future__ import annotations

import random

from service.flows.airspace_reads import tenant_view
from service.flows.intent_documents import StoredIntent


def _counted(view, intent: StoredIntent) -> str:
    """The label by its definition: one more than the others listed before it."""
    if intent.owner == view.tenant:
        return intent.intent_id
    key = (intent.departure_at, intent.expires_at, intent.intent_id)
    before = sum((o.departure_at, o.expires_at, o.intent_id) < key for o in view.others)
    return f"reserved-{before + 1}"


def test_labels_are_each_intents_place_among_the_others():
    rng = random.Random(3)
    intents = [
        StoredIntent(f"i{k:03d}", f"t{k % 5}", rng.choice([0.0, 60.0, 120.0]), 900.0 + k % 3, ())
        for k in range(120)
    ]
    view = tenant_view("t0", intents)
    released = StoredIntent("gone", "t2", 60.0, 901.0, ())  # one no longer in the view
    for intent in (*view.own, *view.others, released):
        assert view.label(intent) == _counted(view, intent)
    assert {view.label(i) for i in view.others} == {f"reserved-{n}" for n in range(1, 97)}
