"""Issue 20's intents target: 1,000 active F3548 intents on Hamburg 1 km2, two replicas or workers.

::

    python -m bench.suites.utm_intents                      # both stores, the target's figures
    python -m bench.suites.utm_intents --stores sqlite --active 200 --checks 100

For each store, side by side: **Redis**, two uvicorn processes (one worker each) on one
throwaway redis-server; **embedded** (SQLite), one uvicorn with two workers on one state folder.
The raw Hamburg 1 km2 file is registered on each server, then ``--active`` intents are posted,
flights drawn clear of each other (:class:`~bench.suites.utm_flights.ClearSky`: the volumes made
here as the service makes them), departing over ``--window-s`` from two hours on (so that none
expires before the audit: every intent accepted must still be listed). Then one timed run per
``--mixes`` share of ``--checks`` intent checks, a check being a POST answered 201 or 409: that
share are a seeded intent's own body sent again (409: the same volumes), the rest new flights
clear of everything sent (201; so the airspace grows past ``--active``). Checks are offered at
``--rate`` per second from ``--senders`` threads (open loop: each timed from the moment it was
due, so a server that falls behind pays for its queue; ``--rate 0`` sends back to back), split
over the replicas; a run starts once no replica has planning in flight (a suggestion of the run
before). Last, ``--race`` flights straight through the map's centre, all crossing it
at one instant (every pair conflicts), are posted at once across the replicas; then every
replica's list is audited (:mod:`bench.suites.utm_audit`): nothing accepted is lost, no
accepted pair's motions conflict.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bench.common.redis_server import redis_available, redis_cpu_s, start_redis
from bench.common.service_process import (
    Server,
    full_collections,
    register_everywhere,
    start_server,
    wait_idle,
)
from bench.suites.utm_audit import audit
from bench.suites.utm_flights import ClearSky, FlightMaker, hamburg_airspace
from bench.suites.utm_load import (
    Check,
    LoadPlan,
    handed_out_states,
    intents_path,
    post_at_once,
    send_load,
)
from bench.suites.utm_rows import (
    TARGET_RATE_PER_S,
    LoadRow,
    RaceRow,
    load_line,
    load_table,
    race_table,
)

__all__ = [
    "LoadRow",
    "Options",
    "RaceRow",
    "load_plan",
    "main",
    "measure_store",
    "replicas",
    "seed_airspace",
]

DATASET = "hamburg_1km2"
_SEED_SENDERS = 4
_LEAD_S = 2 * 3600.0  # the first departure after the start: longer than a run takes
OFFERED_RATE_PER_S = 1.1 * TARGET_RATE_PER_S
"""The default offered rate: above the target's, since checks/s counts from the first check's
due time to the last answer (N checks offered at r per s take (N - 1) / r plus the last one's
latency), so at exactly 200/s offered it stays below 200 however fast every check is answered."""
_ENV = {"SKYROUTE_MAX_INTENTS_PER_TENANT": "100000"}  # one tenant holds the whole airspace


@dataclass(frozen=True)
class Options:
    """One run's sizes (see the command's help)."""

    active: int
    checks: int
    rate_per_s: float  # 0: back to back
    senders: int
    mixes: tuple[float, ...]  # each timed run's share of checks sent again (409)
    window_s: float
    race: int
    seed: int


@contextmanager
def replicas(store: str, tree: Path | None = None) -> Iterator[tuple[list[Server], str | None]]:
    """Redis: two one-worker servers on one redis-server; SQLite: one server of two workers.

    Yields the servers and the redis-server's URL (None for SQLite). ``tree``: serve that
    checkout's code (another revision) instead of this one's.
    """
    with ExitStack() as stack:
        if store == "redis":
            url = stack.enter_context(start_redis())
            env = {**_ENV, "SKYROUTE_REDIS_URL": url}
            yield [stack.enter_context(start_server(1, env, tree=tree)) for _ in range(2)], url
            return
        folder = stack.enter_context(tempfile.TemporaryDirectory(prefix="skyroute-utm-"))
        env = {**_ENV, "SKYROUTE_STATE_DIR": folder}
        yield [stack.enter_context(start_server(2, env, tree=tree))], None


def _encoded(bodies: Sequence[dict]) -> tuple[bytes, ...]:
    return tuple(json.dumps(body).encode() for body in bodies)


def seed_airspace(servers: list[Server], map_id: str, sky: ClearSky, base: float, o: Options, rng):
    """Post ``o.active`` flights clear of each other; (the bodies accepted, their ids)."""
    bodies = _encoded([sky.draw(rng, base, o.window_s) for _ in range(o.active)])
    checks, _ = send_load(
        servers, map_id, LoadPlan(bodies, ("seed",) * len(bodies), None, _SEED_SENDERS)
    )
    accepted = [c for c in checks if c.intent_id is not None]
    return [bodies[c.index] for c in accepted], {str(c.intent_id) for c in accepted}


def load_plan(
    seeded: Sequence[bytes], sky: ClearSky, base: float, o: Options, rng, share: float
) -> LoadPlan:
    """``o.checks`` checks: ``share`` of them a seed sent again (409), the rest new clear ones."""
    bodies, kinds = [], []
    for again in rng.random(o.checks) < share:
        if again:
            bodies.append(seeded[int(rng.integers(len(seeded)))])
        else:
            bodies.append(json.dumps(sky.draw(rng, base, o.window_s)).encode())
        kinds.append("again" if again else "new")
    return LoadPlan(tuple(bodies), tuple(kinds), o.rate_per_s or None, o.senders)


def _others(statuses: Sequence[int]) -> str:
    """The statuses other than 201 and 409, counted ("-" when none; 0 is no answer)."""
    counts = Counter(status for status in statuses if status not in (201, 409))
    return ", ".join(f"{status} x {n}" for status, n in sorted(counts.items())) or "-"


def _collected(
    before: Sequence[tuple[int, float] | None], after: Sequence[tuple[int, float] | None]
) -> tuple[int, float] | None:
    """The servers' full collections between the two readings: count and ms (None: unknown)."""
    if any(reading is None for reading in (*before, *after)):
        return None
    pairs = [(a, b) for a, b in zip(before, after, strict=True) if a is not None and b is not None]
    return sum(b[0] - a[0] for a, b in pairs), 1e3 * sum(b[1] - a[1] for a, b in pairs)


def _lane_outcomes(checks: Sequence[Check]) -> str:
    """Each refusal whose suggestion was planned: what it gave, and how long its answer took."""
    return ", ".join(f"{c.lane_outcome} ({1e3 * c.latency_s:.0f} ms)" for c in checks if c.lane)


def _handed_out(kept: Sequence[tuple[str, float | None]]) -> str:
    """Each suggestion handed out later: what it became, and how long a planned one took."""
    return ", ".join(state if ms is None else f"{state} ({ms:.0f} ms)" for state, ms in kept)


def _load_row(
    store: str,
    share: float,
    active: int,
    checks: list[Check],
    wall_s: float,
    collected: tuple[int, float] | None,
) -> LoadRow:
    answered = [c for c in checks if c.status in (201, 409)]
    return LoadRow(
        store=store,
        again_share=share,
        active_before=active,
        checks=len(checks),
        wall_s=wall_s,
        latencies_ms=tuple(1e3 * c.latency_s for c in answered),
        others_ms=tuple(1e3 * c.latency_s for c in answered if not c.lane),
        accepted=sum(c.status == 201 for c in checks),
        refused=sum(c.status == 409 for c in checks),
        suggested=sum(c.suggested for c in checks),
        other=_others([c.status for c in checks]),
        sender_late_ms=tuple(1e3 * c.sender_late_s for c in checks),
        full_collections=collected,
    )


def _race(servers: list[Server], map_id: str, maker: FlightMaker, departure: float, count: int):
    """``count`` flights through the centre, crossing it together, posted at once; the answers."""
    min_x, min_y, max_x, max_y = maker.bounds
    centre = np.array([(min_x + max_x) / 2, (min_y + max_y) / 2])
    arm = 0.4 * min(max_x - min_x, max_y - min_y)
    bodies = []
    for k in range(count):
        angle = math.pi * k / count
        offset = arm * np.array([math.cos(angle), math.sin(angle)])
        points = np.vstack([centre - offset, centre + offset])
        times = np.array([0.0, 2 * arm / 10.0])
        bodies.append(maker.body(points, times, departure))
    encoded = _encoded(bodies)
    path = intents_path(map_id)
    return post_at_once([(servers[k % len(servers)], path, b) for k, b in enumerate(encoded)])


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def measure_store(store: str, o: Options, log=_stderr) -> tuple[list[LoadRow], RaceRow]:
    """Seed, load (offered rate, then back to back), race and audit one store."""
    sky, raw = hamburg_airspace(DATASET)
    rng = np.random.default_rng(o.seed)
    with replicas(store) as (servers, url):
        map_id = ""
        for server in servers:
            map_id = register_everywhere(server, {**raw, "only_buildings": True})["map_id"]
        base = time.time() + _LEAD_S  # nothing accepted expires while the run lasts
        started = time.perf_counter()
        seeded, accepted = seed_airspace(servers, map_id, sky, base, o, rng)
        seed_s = time.perf_counter() - started
        log(f"{store}: {len(accepted)} of {o.active} seeded in {seed_s:.0f} s")
        rows = []
        for share in o.mixes:
            waited = max(wait_idle(server) for server in servers)  # no suggestion from before
            log(f"{store}: idle after {waited:.1f} s")
            plan = load_plan(seeded, sky, base, o, rng, share)
            before = [full_collections(server) for server in servers]
            redis_before = redis_cpu_s(url) if url else 0.0
            checks, wall = send_load(servers, map_id, plan)
            collected = _collected(before, [full_collections(server) for server in servers])
            row = _load_row(store, share, len(accepted), checks, wall, collected)
            if url:
                redis_ms = (redis_cpu_s(url) - redis_before) * 1e3 / len(checks)
                row = replace(row, redis_cpu_ms=redis_ms)
            handed = handed_out_states(servers, checks)
            planned = sum(state == "planned" for state, _ in handed)
            row = replace(row, handed_out=(len(handed), planned))
            rows.append(row)
            accepted |= {c.intent_id for c in checks if c.intent_id is not None}
            log(" | ".join(load_line(rows[-1])))
            log(f"{store} {share:.0%}: the lane's plans: {_lane_outcomes(checks) or 'none'}")
            log(f"{store} {share:.0%}: handed out later: {_handed_out(handed) or 'none'}")
        answers = _race(servers, map_id, sky.maker, base + o.window_s + 1800.0, o.race)
        race_ids = {data["intent_id"] for status, data in answers if status == 201 and data}
        found = audit(servers, map_id, accepted | race_ids, sky.maker.frame, base)
    race = RaceRow(
        store=store,
        posted=len(answers),
        accepted=sum(status == 201 for status, _ in answers),
        refused=sum(status == 409 for status, _ in answers),
        other=_others([status for status, _ in answers]),
        audit=found,
    )
    return rows, race


def _parse(argv: Sequence[str] | None) -> tuple[list[str], Options]:
    parser = argparse.ArgumentParser(prog="python -m bench.suites.utm_intents", description=__doc__)
    parser.add_argument("--stores", default="redis,sqlite", help="comma-separated")
    parser.add_argument("--active", type=int, default=1000, help="intents seeded first")
    parser.add_argument("--checks", type=int, default=200, help="checks per timed run")
    parser.add_argument(
        "--rate", type=float, default=OFFERED_RATE_PER_S, help="offered per s (0: back to back)"
    )
    parser.add_argument("--senders", type=int, default=16, help="sender threads")
    parser.add_argument("--mixes", default="0.5,0", help="each run's share sent again (409)")
    parser.add_argument("--window-s", type=float, default=6 * 3600.0, help="departures spread")
    parser.add_argument("--race", type=int, default=50, help="conflicting creations at once")
    parser.add_argument("--seed", type=int, default=20)
    a = parser.parse_args(argv)
    mixes = tuple(float(share) for share in a.mixes.split(",") if share)
    options = Options(a.active, a.checks, a.rate, a.senders, mixes, a.window_s, a.race, a.seed)
    return [s for s in a.stores.split(",") if s], options


def main(argv: Sequence[str] | None = None) -> int:
    """Measure every store and print the two tables."""
    stores, o = _parse(argv)
    if "redis" in stores and (why := redis_available()) is not None:
        raise SystemExit(why)
    results = [measure_store(store, o) for store in stores]
    print(
        f"\nF3548 intents on {DATASET}: {o.active} seeded clear of each other over "
        f"{o.window_s / 3600:g} h; each run {o.checks} checks offered at {o.rate_per_s:g}/s "
        f"(0: back to back) from {o.senders} senders, a share of them a seed sent again (409), "
        f"the rest new flights clear of all (201); {os.cpu_count()} cores for the servers, "
        f"redis and the load together\n"
    )
    print("\n".join(load_table([row for rows, _ in results for row in rows])))
    print("\n".join(race_table([race for _, race in results])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
