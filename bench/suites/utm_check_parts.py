"""Where one intent check's time goes, part by part, with 1,000 active intents (in-process).

::

    python -m bench.suites.utm_check_parts                   # SQLite and Redis, 1,000 active
    python -m bench.suites.utm_check_parts --stores sqlite --active 200

The app is built in this process on a fresh store (a temporary SQLite folder, or a throwaway
redis-server); the raw Hamburg 1 km2 file is registered; ``--active`` flights clear of each
other (:class:`~bench.suites.utm_flights.ClearSky`, as in :mod:`bench.suites.utm_intents`) are
written straight into the store as the service writes them (its own volumes, documents and
extents). Then the parts of ``POST .../intents`` are timed one by one on ``--repeats`` new
clear flights (each accepted), the median of each part over them, with the service's own
functions: reading and checking the body, making the volumes, their area x time, the
document, the store's accept with its conflict check (and within it: decoding the neighbours
the store read as a process that never read them does, sifting them as the accept does
instead, the accept's sieve of them again, the same neighbours decoded from the read cache,
the exact 4D check), the answer; what
a refusal's suggestion adds before it plans (reading the whole airspace, then only its window);
and what a ``PUT`` or ``DELETE`` reads before it writes (its intent read alone by id).
Prints a Markdown table of milliseconds per part.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import orjson

from bench.common.markdown import num, table
from bench.common.redis_server import start_redis
from bench.suites.utm_flights import hamburg_airspace

__all__ = ["main", "measure"]

T = TypeVar("T")
DATASET = "hamburg_1km2"
WINDOW_S = 6 * 3600.0


@contextmanager
def _app(store: str) -> Iterator[Any]:
    """A test client of a new app on a fresh store of that kind."""
    from fastapi.testclient import TestClient

    from service.app.settings import Settings
    from service.main import create_app

    with tempfile.TemporaryDirectory(prefix="skyroute-parts-") as folder:
        if store == "redis":
            with start_redis() as url:
                settings = Settings(state_dir=Path(folder), redis_url=url, demo_map=False)
                with TestClient(create_app(settings)) as client:
                    yield client
            return
        with TestClient(create_app(Settings(state_dir=Path(folder), demo_map=False))) as client:
            yield client


def _ready(client: Any) -> None:
    deadline = time.monotonic() + 600
    while client.get("/readyz").status_code != 200:
        if time.monotonic() > deadline:
            raise RuntimeError("the app never became ready")
        time.sleep(0.1)


def _seeing(check: Callable[[Sequence[Any]], Any], seen: list[Sequence[Any]]) -> Any:
    """The store's multi-candidate check over ``check``, keeping the neighbours it was given."""

    def multi(candidate: Any, near: Sequence[Any]) -> Any:
        seen.append(near)
        return check(near)

    return multi


def _decoded(records: Sequence[Any], settings: Any) -> list[Any]:
    """Each record's document decoded as a process that never read it does (no cache)."""
    from service.flows.intent_documents import decode

    return [decode(record.document, settings) for record in records]


def _sifted(records: Sequence[Any], candidate: Any) -> int:
    """How many of the records the accept's sieve keeps for the candidate (decoded then)."""
    from service.flows.intent_sieve import may_meet
    from service.utm import spans_of

    spans = spans_of(candidate.airspace)
    return sum(may_meet(record.document, spans) for record in records)


def measure(store: str, active: int, repeats: int, seed: int = 20) -> dict[str, float]:
    """Milliseconds per part of a check on ``store`` with ``active`` intents (medians)."""
    from service.flows import airspace, intent_conflicts, intent_making, intent_updates
    from service.flows.airspace_reads import readable_intents, readable_near
    from service.flows.intent_documents import StoredIntent, record_of
    from service.flows.intent_views import response_json
    from service.flows.suggestions import reach_of
    from service.flows.utm_wire import volume_settings
    from service.schemas.airspace import IntentRequest
    from service.utm import first_conflict, reserved_area_time, spans_of

    sky, raw = hamburg_airspace(DATASET)
    rng = np.random.default_rng(seed)
    with _app(store) as client:
        _ready(client)
        map_id = client.post("/v1/maps", json={**raw, "only_buildings": True}).json()["map_id"]
        runtime = client.app.state.runtime
        entry = runtime.lookup(map_id)
        base, now = time.time() + 120.0, time.time()

        def intent_of(body: dict[str, Any]) -> StoredIntent:
            sent = airspace.sent_flight(IntentRequest.model_validate(body))
            return intent_making.flight_of(runtime, entry, sent, now).new_intent("anonymous")

        def check_of(other: StoredIntent) -> Any:
            return intent_conflicts.volume_check(runtime, entry, other, [])

        for _ in range(active):
            record = record_of(intent_of(sky.draw(rng, base, WINDOW_S)))
            runtime.store.accept_intent(entry.map_id, record, lambda near: None, now)
        walls: dict[str, list[float]] = {}

        def timed(part: str, work: Callable[..., T], *args: Any) -> T:
            started = time.perf_counter()
            result = work(*args)
            walls.setdefault(part, []).append(1e3 * (time.perf_counter() - started))
            return result

        def met(candidate: StoredIntent, pairs: Sequence[Any]) -> list[Any]:
            return [first_conflict(candidate.airspace, other.airspace) for _, other in pairs]

        store = runtime.store
        settings = volume_settings(runtime.settings)
        for _ in range(repeats):  # each a new clear flight, accepted: the store grows by these
            body = sky.draw(rng, base, WINDOW_S)
            request = timed("read and check the body", IntentRequest.model_validate, body)
            sent = airspace.sent_flight(request)
            flight = timed(
                "volumes and area (flight_of)", intent_making.flight_of, runtime, entry, sent, now
            )
            timed("  of which the area x time", reserved_area_time, flight.volumes)
            candidate = intent_of(body)
            record = timed("the document (record_of)", record_of, candidate)
            seen: list[Sequence[Any]] = []
            multi = _seeing(check_of(candidate), seen)
            timed(
                "the store's accept, check inside",
                store.accept_intents,
                entry.map_id,
                [record],
                multi,
                now,
            )
            timed("  decode the neighbours read the first time", _decoded, seen[0], settings)
            kept = timed("  sieve them instead (intent_sieve)", _sifted, seen[0], candidate)
            spans = spans_of(candidate.airspace)
            again = "  the accept's sieve again (kept limits)"
            timed(again, readable_near, runtime, entry, seen[0], spans)
            readable_intents(runtime, entry, seen[0])  # decoded and kept now, untimed
            pairs = timed(
                "  the neighbours again (read cache)", readable_intents, runtime, entry, seen[0]
            )
            timed("  exact 4D check of the neighbours", met, candidate, pairs)
            walls.setdefault("neighbours read (count)", []).append(float(len(seen[0])))
            walls.setdefault("  of which the sieve keeps (count)", []).append(float(kept))
            answer = timed(
                "the answer (response_json)", response_json, entry, map_id, candidate, []
            )
            timed("the answer's JSON", orjson.dumps, answer)
        reach = reach_of(runtime, base + WINDOW_S / 2)  # a refusal departing mid-airspace
        one = candidate.intent_id  # the last one accepted: a change or release of it reads it

        def _by_id(intent_id: str) -> StoredIntent:
            return intent_updates.owned_by_id(runtime, entry, map_id, intent_id, "anonymous")

        for _ in range(max(1, repeats // 5)):
            # by id first: right after a whole read it pays for that read's garbage
            timed("a PUT or DELETE: read its one intent by id", _by_id, one)
            timed(
                "a suggestion: read the whole airspace (before)",
                airspace.airspace_view,
                runtime,
                entry,
                "anonymous",
            )
            view = timed(
                "a suggestion: read what can refuse it",
                airspace.airspace_view,
                runtime,
                entry,
                "anonymous",
                reach,
            )
            walls.setdefault("  intents it reads (count)", []).append(
                float(len(view.own) + len(view.others))
            )
        parts = {part: statistics.median(values) for part, values in walls.items()}
        active = runtime.store.active_intents(entry.map_id, now)
        parts["active (count)"] = float(len(active))
        parts["  their documents (MB)"] = sum(len(r.document) for r in active) / 1e6
    return parts


def main(argv: Sequence[str] | None = None) -> int:
    """Measure each store and print the table."""
    parser = argparse.ArgumentParser(prog="python -m bench.suites.utm_check_parts")
    parser.add_argument("--stores", default="sqlite,redis", help="comma-separated")
    parser.add_argument("--active", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args(argv)
    stores = [name for name in args.stores.split(",") if name]
    results = {}
    for store in stores:
        results[store] = measure(store, args.active, args.repeats)
        print(f"{store}: {results[store]}", file=sys.stderr, flush=True)
    names = list(results[stores[0]])
    rows = [[name, *(num(results[s][name], 2) for s in stores)] for name in names]
    print(f"one intent check's parts on {DATASET}, {args.active} active, ms (median)\n")
    print("\n".join(table(["part", *stores], rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
