"""How long a refusal's suggestion takes in the 1,000-intent airspace (in-process, one at a time).

::

    python -m bench.suites.utm_suggestion_time                    # 12 seeded flights sent again
    python -m bench.suites.utm_suggestion_time --flights 20 --store redis
    python -m bench.suites.utm_suggestion_time --profile out.pstats   # cProfile of the planning

The app is built in this process on a fresh store (a temporary SQLite folder, or a throwaway
redis-server), as :mod:`bench.suites.utm_check_parts` builds it; the raw Hamburg 1 km2 file is
registered and ``--active`` flights clear of each other (:class:`~bench.suites.utm_load.ClearSky`,
as in :mod:`bench.suites.utm_intents`) are written straight into the store. Then ``--flights``
of those seeded flights (drawn with their own seed) are posted again, one at a time: each is a
sure 409, and its suggestion is planned in the lane with nothing else running. For each the
table gives the 409's ``planning_ms`` (or the request's wall time where no suggestion came), and
whether a suggestion came or why not (the reason's problem code); then the medians and how many
ran out of the suggestion deadline (``planning_timeout``). A suggestion that came is posted at
once (and deleted again, so the next flight sees the same airspace): its status is the last
column (201: accepted).
"""

from __future__ import annotations

import argparse
import cProfile
import re
import statistics
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.common.markdown import num, table
from bench.suites.utm_check_parts import _app, _ready
from bench.suites.utm_flights import hamburg_airspace
from bench.suites.utm_load import intents_path

__all__ = ["Timed", "main", "measure"]

DATASET = "hamburg_1km2"
WINDOW_S = 6 * 3600.0
_CODE = re.compile(r"no suggestion \(([a-z_]+)\)")


@dataclass(frozen=True)
class Timed:
    """One refused flight's suggestion: how long, whether one came (else the code), its post."""

    index: int
    planning_ms: float
    wall_ms: float
    outcome: str
    posted: int | None


def _outcome(problem: dict[str, Any]) -> str:
    if problem.get("suggestion") is not None:
        return "suggested"
    reason = problem.get("suggestion_reason") or "no reason"
    found = _CODE.match(reason)
    return found.group(1) if found else reason[:40]


def _posted(client: Any, map_id: str, suggestion: dict[str, Any]) -> int:
    """The status of posting the suggestion at once; an accepted one is deleted again."""
    answer = client.post(intents_path(map_id), json=suggestion["body"])
    if answer.status_code == 201:
        made = answer.json()
        client.delete(f"{intents_path(map_id)}/{made['intent_id']}", params={"ovn": made["ovn"]})
    return answer.status_code


def _seeded(client: Any, map_id: str, active: int, seed: int) -> list[dict[str, Any]]:
    """``active`` clear flights written into the store; their bodies."""
    from service.flows import airspace, intent_making
    from service.flows.intent_documents import record_of
    from service.schemas.airspace import IntentRequest

    sky, _ = hamburg_airspace(DATASET)
    rng = np.random.default_rng(seed)
    runtime = client.app.state.runtime
    entry = runtime.lookup(map_id)
    base, now = time.time() + 120.0, time.time()
    bodies = []
    for _ in range(active):
        body = sky.draw(rng, base, WINDOW_S)
        sent = airspace.sent_flight(IntentRequest.model_validate(body))
        intent = intent_making.flight_of(runtime, entry, sent, now).new_intent("anonymous")
        runtime.store.accept_intent(entry.map_id, record_of(intent), lambda near: None, now)
        bodies.append(body)
    return bodies


@contextmanager
def _profiled(profiler: cProfile.Profile | None) -> Iterator[None]:
    """While open, every suggestion's planning runs under ``profiler`` (in the lane's thread)."""
    from service.flows import suggestions

    if profiler is None:
        yield
        return
    planned = suggestions.planned

    def profiled(*args: Any) -> Any:
        return profiler.runcall(planned, *args)

    suggestions.planned = profiled  # type: ignore[assignment]
    try:
        yield
    finally:
        suggestions.planned = planned


def _unplannable(outcome: str) -> bool:
    """Whether the refused flight cannot be planned at all (an end inside a building or margin)."""
    return outcome.startswith(("start_", "goal_"))


def _sent_again(client: Any, map_id: str, index: int, body: dict[str, Any]) -> Timed | str:
    """The seeded flight posted again (a sure 409): its suggestion, or the code if unplannable."""
    started = time.perf_counter()
    answer = client.post(intents_path(map_id), json=body)
    wall_ms = 1e3 * (time.perf_counter() - started)
    if answer.status_code != 409:
        raise RuntimeError(f"a seeded flight sent again got {answer.status_code}")
    problem = answer.json()
    outcome = _outcome(problem)
    if _unplannable(outcome):
        return outcome
    suggestion = problem.get("suggestion")
    planning = suggestion["planning_ms"] if suggestion else wall_ms
    posted = _posted(client, map_id, suggestion) if suggestion else None
    return Timed(index, planning, wall_ms, outcome, posted)


def measure(
    store: str, active: int, flights: int, seed: int = 20, profile: str | None = None
) -> tuple[list[Timed], list[str]]:
    """``flights`` plannable seeded flights sent again: each suggestion's time and outcome.

    Seeded flights with an end in a building or its margin (about half) are skipped: their
    refusal says so at once, with no search; their outcomes are the second list.
    """
    _, raw = hamburg_airspace(DATASET)
    profiler = cProfile.Profile() if profile else None
    with _app(store) as client, _profiled(profiler):
        _ready(client)
        map_id = client.post("/v1/maps", json={**raw, "only_buildings": True}).json()["map_id"]
        bodies = _seeded(client, map_id, active, seed)
        order = np.random.default_rng(seed + 1).permutation(len(bodies))
        timed: list[Timed] = []
        skipped: list[str] = []
        for index in order:
            if len(timed) >= flights:
                break
            found = _sent_again(client, map_id, int(index), bodies[int(index)])
            if isinstance(found, Timed):
                timed.append(found)
            else:
                skipped.append(found)
    if profiler is not None and profile:
        profiler.dump_stats(profile)
    return timed, skipped


def _summary(timed: Sequence[Timed]) -> list[str]:
    came = [t.planning_ms for t in timed if t.outcome == "suggested"]
    out = sum(t.outcome == "planning_timeout" for t in timed)
    accepted = sum(t.posted == 201 for t in timed)
    lines = [
        f"- suggestions: {len(came)} of {len(timed)}, posted at once and accepted: {accepted}",
        f"- ran out of the deadline (planning_timeout): {out}",
        f"- median planning ms, suggestions that came: {num(statistics.median(came), 1)}"
        if came
        else "- median planning ms, suggestions that came: -",
        f"- median ms, every refusal (wall where none came): "
        f"{num(statistics.median(t.planning_ms for t in timed), 1)}",
    ]
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    """Measure and print the table and the summary."""
    parser = argparse.ArgumentParser(prog="python -m bench.suites.utm_suggestion_time")
    parser.add_argument("--store", default="sqlite", choices=("sqlite", "redis"))
    parser.add_argument("--active", type=int, default=1000)
    parser.add_argument("--flights", type=int, default=12)
    parser.add_argument("--seed", type=int, default=20)
    parser.add_argument("--profile", default=None, help="write a cProfile of the posts here")
    args = parser.parse_args(argv)
    timed, skipped = measure(args.store, args.active, args.flights, args.seed, args.profile)
    rows = [
        [str(t.index), num(t.planning_ms, 1), num(t.wall_ms, 1), t.outcome, str(t.posted or "-")]
        for t in timed
    ]
    print(f"suggestions on {DATASET}, {args.active} active ({args.store}), seeded flights again\n")
    print("\n".join(table(["seed #", "planning ms", "wall ms", "outcome", "posted"], rows)))
    print()
    print("\n".join(_summary(timed)))
    kinds = ", ".join(f"{code} {skipped.count(code)}" for code in sorted(set(skipped)))
    print(f"- skipped as unplannable (an end in a building or margin): {len(skipped)} ({kinds})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
