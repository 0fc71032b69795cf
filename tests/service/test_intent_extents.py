"""An intent's extent (the store's index) never hides a conflict: it only leaves out far ones.

Since issue 20 a conflict is two intents' volumes meeting (:func:`service.utm.first_conflict`),
so the extent is checked against that rather than the motions' closest approach.
"""

from __future__ import annotations

import numpy as np

from service.flows.intent_documents import IntentPath, StoredIntent, record_of
from service.utm import VolumeSettings, first_conflict, volumes_of_path


def _intent(rng: np.random.Generator, index: int) -> StoredIntent:
    """A random flight over a 120 m square in the first 200 s: straight, a hold or a dog-leg."""
    count = int(rng.integers(1, 4))
    points = tuple((float(x), float(y)) for x, y in rng.uniform(0, 120, size=(count, 2)))
    heights = tuple(float(z) for z in rng.uniform(10, 60, size=count))
    steps = rng.uniform(0, 40, size=count - 1)
    times = (0.0, *np.cumsum(steps).tolist())
    departure = float(rng.uniform(0, 200))
    radius, safety = float(rng.uniform(0.2, 3)), float(rng.uniform(0, 5))
    path = IntentPath(radius, safety, times, points, heights)
    hold_until = departure + times[-1] + float(rng.uniform(0, 30))
    volumes = volumes_of_path(path.flown(departure, hold_until), VolumeSettings())
    expires = max(volume.end_s for volume in volumes)
    return StoredIntent(f"i{index}", "t", departure, expires, volumes, path)


def test_every_pair_in_conflict_has_overlapping_extents():
    rng = np.random.default_rng(22)
    intents = [_intent(rng, i) for i in range(120)]
    records = [record_of(intent) for intent in intents]
    conflicts = apart = 0
    for i in range(len(intents)):
        for j in range(i + 1, len(intents)):
            meets = records[i].may_meet(records[j])
            assert meets == records[j].may_meet(records[i])
            if first_conflict(intents[i].volumes, intents[j].volumes) is not None:
                conflicts += 1
                assert meets, (intents[i], intents[j])
            apart += not meets
    assert conflicts > 50 and apart > 2_000  # both cases are there (7,140 pairs)
