"""An intent's extent (the store's index) never hides a conflict: it only leaves out far ones."""

from __future__ import annotations

import numpy as np

from planner import conflict_between
from service.flows.intent_documents import StoredIntent, record_of


def _intent(rng: np.random.Generator, index: int) -> StoredIntent:
    """A random flight over a 120 m square in the first 200 s: straight, a hold or a dog-leg."""
    count = int(rng.integers(1, 4))
    points = tuple((float(x), float(y)) for x, y in rng.uniform(0, 120, size=(count, 2)))
    steps = rng.uniform(0, 40, size=count - 1)
    times = (0.0, *np.cumsum(steps).tolist())
    departure = float(rng.uniform(0, 200))
    radius, safety = float(rng.uniform(0.2, 3)), float(rng.uniform(0, 5))
    expires = departure + times[-1] + float(rng.uniform(0, 30))
    return StoredIntent(f"i{index}", "t", departure, expires, radius, safety, times, points)


def test_every_pair_in_conflict_has_overlapping_extents():
    rng = np.random.default_rng(22)
    intents = [_intent(rng, i) for i in range(120)]
    records = [record_of(intent) for intent in intents]
    motions = [intent.motion(0.0) for intent in intents]
    conflicts = apart = 0
    for i in range(len(intents)):
        for j in range(i + 1, len(intents)):
            meets = records[i].may_meet(records[j])
            assert meets == records[j].may_meet(records[i])
            if conflict_between(motions[i], motions[j]) is not None:
                conflicts += 1
                assert meets, (intents[i], intents[j])
            apart += not meets
    assert conflicts > 50 and apart > 2_000  # both cases are there (7,140 pairs)
