"""The collector's work over a kept airspace: tracked objects an intent, a full collection.

::

    python -m bench.suites.utm_gc                  # 1,000 intents, Redis
    python -m bench.suites.utm_gc --intents 300 --store sqlite

A replica keeps every intent it has accepted or read (:mod:`service.flows.airspace_reads`), and
Python's cyclic collector scans every tracked object it has not frozen at each full
(generation 2) collection: a replica stops for that long. The app is built in this process on a
fresh store (:mod:`bench.suites.utm_check_parts`' ``_app``; start-up ends with
``gc.freeze()``), the raw Hamburg 1 km2 file is registered, and ``--intents`` clear flights
(:class:`~bench.suites.utm_flights.ClearSky`) are posted one by one (the app keeps each as it
accepts it); the airspace is then listed once (which decodes any it did not keep). It prints
the tracked objects per intent, by type, and the median wall time of a full collection over
five, before and after the intents.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time
from collections import Counter
from collections.abc import Sequence

import numpy as np

from bench.common.markdown import num, table
from bench.suites.utm_check_parts import DATASET, WINDOW_S, _app, _ready
from bench.suites.utm_flights import hamburg_airspace
from bench.suites.utm_load import intents_path

__all__ = ["main", "measure"]

_COLLECTIONS = 5


def _full_collection_ms() -> float:
    walls = []
    for _ in range(_COLLECTIONS):
        started = time.perf_counter()
        gc.collect(2)
        walls.append(1e3 * (time.perf_counter() - started))
    return statistics.median(walls)


def _tracked() -> Counter[str]:
    gc.collect(2)
    return Counter(type(thing).__name__ for thing in gc.get_objects())


def measure(store: str, intents: int, seed: int = 20) -> tuple[Counter[str], float, float]:
    """Tracked objects the intents added (by type), full collection ms before and after."""
    sky, raw = hamburg_airspace(DATASET)
    rng = np.random.default_rng(seed)
    with _app(store) as client:
        _ready(client)
        map_id = client.post("/v1/maps", json={**raw, "only_buildings": True}).json()["map_id"]
        before, before_ms = _tracked(), _full_collection_ms()
        base = time.time() + 120.0
        for _ in range(intents):
            answer = client.post(intents_path(map_id), json=sky.draw(rng, base, WINDOW_S))
            if answer.status_code != 201:
                raise RuntimeError(f"a clear flight was answered {answer.status_code}")
        client.get(intents_path(map_id))
        after, after_ms = _tracked(), _full_collection_ms()
    added = Counter({name: after[name] - before[name] for name in after})
    return +added, before_ms, after_ms


def main(argv: Sequence[str] | None = None) -> int:
    """Measure and print the table."""
    parser = argparse.ArgumentParser(prog="python -m bench.suites.utm_gc")
    parser.add_argument("--store", default="redis", choices=("redis", "sqlite"))
    parser.add_argument("--intents", type=int, default=1000)
    args = parser.parse_args(argv)
    added, before_ms, after_ms = measure(args.store, args.intents)
    total = sum(added.values())
    print(
        f"tracked objects {args.intents} kept intents added on {DATASET} ({args.store}): "
        f"{total:,} ({total / args.intents:.1f} an intent); a full collection "
        f"{num(before_ms, 1)} ms before them, {num(after_ms, 1)} ms after (median of "
        f"{_COLLECTIONS})\n"
    )
    rows = [
        [name, f"{count:,}", num(count / args.intents, 1)] for name, count in added.most_common(8)
    ]
    print("\n".join(table(["type", "objects", "an intent"], rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
