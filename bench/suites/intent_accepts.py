"""One run of the intent-scaling bench: seed a store with active intents, then time accepts.

Run as a script by :mod:`bench.suites.intent_scaling` in a process of its own, with the
service of the checkout under test first on ``PYTHONPATH`` (so it imports nothing from
``bench``): ``python -P bench/suites/intent_accepts.py '{"count": 1000, ...}'``. It builds the
app in-process (``fastapi.testclient``), writes ``count`` intents straight into its store
(spread over the demo map and the next day, as the service's own records, without a conflict
check), then posts ``accepts`` more through ``POST /v1/airspace/demo/intents`` one after the
other and prints one JSON line: each accept's wall time and status. Seeds and accepts depart
at the same offsets from one clock reading, so every tree meets the same airspace (the same
accepts conflict) however long its seeding takes.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
import uuid
from pathlib import Path
from typing import Any

import numpy as np

_SPEED_MPS = 5.0
_DAY_S = 86_400.0


def _flight(rng: np.random.Generator) -> tuple[list[tuple[float, float]], list[float]]:
    """Two to four waypoints on the demo map (20..380 m) flown at 5 m/s."""
    points = rng.uniform(20.0, 380.0, size=(int(rng.integers(2, 5)), 2))
    legs = np.hypot(*np.diff(points, axis=0).T)
    times = np.concatenate([[0.0], np.cumsum(legs) / _SPEED_MPS])
    return [(float(x), float(y)) for x, y in points], [float(t) for t in times]


def _volume_intent(
    runtime: Any, documents: Any, points: list, times: list, departure: float, margin: float
) -> Any:
    """An intent as issue 20's service stores it: its path and the volumes made from it."""
    from service.flows.utm_wire import volume_settings
    from service.utm import volumes_of_path

    heights = (30.0,) * len(points)
    path = documents.IntentPath(0.5, 0.6, tuple(times), tuple(points), heights)
    hold_until = departure + times[-1] + margin
    volumes = volumes_of_path(path.flown(departure, hold_until), volume_settings(runtime.settings))
    expires = max(volume.end_s for volume in volumes)
    return documents.StoredIntent(uuid.uuid4().hex, "seed", departure, expires, volumes, path)


def _seed(runtime: Any, map_id: str, count: int, base: float, rng: np.random.Generator) -> None:
    """``count`` intents departing in the day after ``base``, stored as the service stores them.

    Written straight into the store, without a conflict check.
    """
    from service.flows import intent_documents as documents
    from service.store import IntentRecord

    now = time.time()
    margin = runtime.settings.intent_margin_s
    for _ in range(count):
        points, times = _flight(rng)
        departure = base + float(rng.uniform(60.0, _DAY_S))
        if hasattr(documents, "IntentPath"):  # issue 20's documents: volumes from the path
            intent = _volume_intent(runtime, documents, points, times, departure, margin)
        else:
            intent = documents.StoredIntent(
                uuid.uuid4().hex,
                "seed",
                departure,
                departure + times[-1] + margin,
                0.5,
                0.6,
                tuple(times),
                tuple(points),
            )
        record_of = getattr(documents, "record_of", None)  # the tree before extents has none
        if record_of is not None:
            record = record_of(intent)
        else:
            record = IntentRecord(intent.intent_id, intent.expires_at, documents.encode(intent))
        runtime.store.accept_intent(map_id, record, lambda active: None, now)


def _ready(client: Any) -> None:
    deadline = time.monotonic() + 300
    while client.get("/readyz").status_code != 200:
        assert time.monotonic() < deadline, "the app never became ready"
        time.sleep(0.05)


def run(options: dict[str, Any]) -> dict[str, Any]:
    """Seed ``options['count']`` intents, time ``options['accepts']`` accepts; the results."""
    from fastapi.testclient import TestClient

    from service.app.settings import Settings
    from service.main import create_app

    rng = np.random.default_rng(options.get("seed", 6))
    with tempfile.TemporaryDirectory(prefix="skyroute-intents-") as folder:
        settings = Settings(state_dir=Path(folder), redis_url=options.get("redis_url"))
        with TestClient(create_app(settings)) as client:
            _ready(client)
            runtime = client.app.state.runtime
            started, base = time.perf_counter(), time.time()  # one clock for seeds and accepts
            _seed(runtime, runtime.demo_map_id, options["count"], base, rng)
            seed_s = time.perf_counter() - started
            walls, statuses = [], []
            for _ in range(options["accepts"]):
                points, times = _flight(rng)
                pairs = zip(points, times, strict=True)
                body = {
                    "waypoints": [{"x": x, "y": y, "t": t} for (x, y), t in pairs],
                    "departure_at": base + float(rng.uniform(60.0, _DAY_S)),
                }
                started = time.perf_counter()
                answer = client.post("/v1/airspace/demo/intents", json=body)
                walls.append(time.perf_counter() - started)
                statuses.append(answer.status_code)
    return {"count": options["count"], "seed_s": seed_s, "walls_s": walls, "statuses": statuses}


if __name__ == "__main__":
    print(json.dumps(run(json.loads(sys.argv[1]))))
