"""The 50-mission Hamburg fleet reserved as F3548 intents (``reserve: true``) against today's plan.

::

    python -m bench.suites.fleet_reserve                 # 50 missions, seed 11 (the fleet suite's)
    python -m bench.suites.fleet_reserve --missions 12 --mission-budget 5

The crossing missions of :mod:`bench.suites.fleet` on Hamburg 1 km2 are posted to the service
in-process (``fastapi.testclient``, a fresh embedded store) twice: ``POST /v1/fleet/plan`` as
today (the fleet planner: UAVs apart at every instant), then with ``"reserve": true`` (each
mission planned so that its volumes clear the ones before it, all accepted as intents or
none). Prints how many missions were reserved, the pairs whose volumes meet among the stored
intents (counted again here from the store, with :func:`service.utm.first_conflict`: target
0), the pairs among the solo plans, and each mission's arrival against today's answer (median,
p90, max, sum) and the wall time of both answers.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import tempfile
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely

from bench.common.datasets import data_root, load_footprints
from bench.common.markdown import num, table
from bench.suites.fleet import crossing_missions
from planner import UAVConfig, build_map

__all__ = ["main", "measure"]

SEED = 11


def _map_body(footprints: Any) -> dict[str, Any]:
    """The footprints as a local map's body (every polygon of a multipolygon its own)."""
    obstacles = []
    for obstacle in footprints.obstacles:
        for k, part in enumerate(shapely.get_parts(obstacle.geometry)):
            rings = [np.asarray(ring.coords)[:-1].tolist() for ring in part.interiors]
            polygon = np.asarray(part.exterior.coords)[:-1].tolist()
            obstacles.append({"id": f"{obstacle.id}-{k}", "polygon": polygon, "holes": rings})
    return {"bounds": list(footprints.bounds), "resolution_m": 1.0, "obstacles": obstacles}


def _arrivals(answer: dict[str, Any]) -> dict[str, float]:
    """Each planned mission's arrival on the fleet's clock, seconds."""
    return {
        plan["id"]: plan["departure_s"] + plan["waypoints"][-1]["t"]
        for plan in answer["plans"]
        if plan["waypoints"]
    }


def _stored_pairs(runtime: Any, map_id: str) -> tuple[int, int]:
    """(stored intents, pairs of them whose volumes meet), read back from the store."""
    from service.flows.airspace_reads import readable_intents
    from service.utm import first_conflict

    entry = runtime.cache.get(map_id)
    records = runtime.store.active_intents(map_id, time.time())
    intents = [intent for _, intent in readable_intents(runtime, entry, records)]
    pairs = itertools.combinations(intents, 2)
    return len(intents), sum(first_conflict(a.airspace, b.airspace) is not None for a, b in pairs)


def measure(missions: int, mission_budget_s: float) -> dict[str, Any]:
    """Post the fleet both ways; the figures of both answers and of the store."""
    from fastapi.testclient import TestClient

    from service.app.settings import Settings
    from service.main import create_app

    root = data_root()
    if root is None:
        raise SystemExit("no benchmark data (set SKYROUTE_BENCH_DATA)")
    footprints = load_footprints(root, "hamburg_1km2")
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    chosen = crossing_missions(city, missions, SEED, UAVConfig())
    bodies = [
        {"id": m.id, "start": list(m.start), "goal": list(m.goal), "departure_s": m.departure_s}
        for m in chosen
    ]
    with tempfile.TemporaryDirectory() as state:
        settings = Settings(
            state_dir=state, fleet_deadline_s=3_600.0, fleet_mission_budget_s=mission_budget_s
        )
        with TestClient(create_app(settings)) as client:
            while client.get("/readyz").status_code != 200:
                time.sleep(0.1)
            map_id = client.post("/v1/maps", json=_map_body(footprints)).json()["map_id"]
            fleet = {"map_id": map_id, "missions": bodies, "departure_at": time.time() + 120}
            timed = {}
            answers = {}
            for name, reserve in (("today", False), ("reserve", True)):
                started = time.perf_counter()
                answer = client.post("/v1/fleet/plan", json={**fleet, "reserve": reserve})
                timed[name] = time.perf_counter() - started
                assert answer.status_code == 200, answer.text
                answers[name] = answer.json()
            stored, meeting = _stored_pairs(client.app.state.runtime, map_id)
    return {"answers": answers, "seconds": timed, "stored": stored, "meeting": meeting}


def _report(figures: dict[str, Any]) -> list[str]:
    today, reserve = figures["answers"]["today"], figures["answers"]["reserve"]
    before, after = _arrivals(today), _arrivals(reserve)
    later = [after[k] - before[k] for k in after if k in before]
    failed = [(p["id"], p["error"]["code"]) for p in reserve["plans"] if p["error"]]
    reservation = reserve["reservation"]
    rows = [
        ["missions", str(len(reserve["plans"]))],
        ["planned today / with reserve", f"{today['planned']} / {reserve['planned']}"],
        ["reserved (stored intents)", f"{reservation['intents']} ({figures['stored']})"],
        ["failed with reserve", ", ".join(f"{i} {c}" for i, c in failed) or "none"],
        ["pairs of stored intents whose volumes meet", str(figures["meeting"])],
        [
            "pairs of cleared plans whose volumes meet (the answer's conflicts)",
            str(reserve["conflicts"]),
        ],
        ["pairs of solo plans whose volumes meet", str(reserve["solo_conflicts"])],
        ["arrival later than today's: median / p90 / max s", _spread(later)],
        ["sum of arrivals later than today's, s", num(sum(later), 1)],
        ["delay against the solo plan today: median / p90 / max s", _spread(_delays(today))],
        [
            "delay against the solo plan with reserve: median / p90 / max s",
            _spread(_delays(reserve)),
        ],
        [
            "makespan today / reserve, s",
            f"{num(today['makespan_s'], 1)} / {num(reserve['makespan_s'], 1)}",
        ],
        [
            "answer wall time today / reserve, s",
            f"{num(figures['seconds']['today'], 1)} / {num(figures['seconds']['reserve'], 1)}",
        ],
    ]
    if reservation["problem"]:
        rows.append(["not reserved because", reservation["problem"]["detail"]])
    return table(["figure", "value"], rows)


def _delays(answer: dict[str, Any]) -> list[float]:
    return [plan["delay_s"] for plan in answer["plans"] if plan["delay_s"] is not None]


def _spread(values: Sequence[float]) -> str:
    if not values:
        return "-"
    ordered = sorted(values)
    p90 = ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]
    return f"{num(statistics.median(ordered), 1)} / {num(p90, 1)} / {num(ordered[-1], 1)}"


def main(argv: Sequence[str] | None = None) -> int:
    """Plan the fleet both ways, print the table."""
    parser = argparse.ArgumentParser(
        prog="python -m bench.suites.fleet_reserve", description=__doc__
    )
    parser.add_argument("--missions", type=int, default=50)
    parser.add_argument(
        "--mission-budget", type=float, default=2.5, help="SKYROUTE_FLEET_MISSION_BUDGET_S"
    )
    args = parser.parse_args(argv)
    figures = measure(args.missions, args.mission_budget)
    print("\n".join(_report(figures)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
