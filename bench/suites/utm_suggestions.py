"""Refused intents answered with a plan, on Hamburg 1 km2: is the suggestion taken, how late is it.

Hand-run: ``python -m bench.suites.utm_suggestions [--fleet 50] [--missions 120] [--updates]``.
The service runs in-process (``fastapi.testclient``) on a fresh embedded store, its airspace
clock held still (so no intent expires while the bench runs; deadlines are wall-clock as
always), the map registered as a local map with its origin (so volumes are F3548 WGS84).

1. **The airspace.** The 50 crossing missions of :mod:`bench.suites.fleet` (eight depots on a
   ring, departures within 60 s) are planned one by one with ``"deconflict": true`` and each
   plan's waypoints posted at the plan's ``departure_at`` at once: how many are accepted
   (the target is all: a deconflicted plan clears the volumes it met).
2. **The refusals.** ``--missions`` other random missions (seeded start-goal pairs of the same
   map, departures within 120 s of the fleet's first) are planned alone (no deconflict) and
   posted; each refused one's ``suggestion.body`` is posted at once (the suggestion may be at
   another cruise level: the solo plans are all at 30 m). With ``--updates`` each is instead
   the change (``PUT`` with its ovn) of an intent of the same path held a day or more ahead,
   and a refused change's suggestion is PUT to that intent at once.

Reported: refused count, suggestions accepted (target >= 99 %), the median and p90 of
(the suggested arrival - the refused departure) / (the refused arrival - the refused
departure) - 1 (target median <= 15 %: the delay as a share of the refused flight, a later
departure counted in), the suggestion's planning time (the 409's ``planning_ms``) and the
refused request's wall time (a POST, or a PUT with ``--updates``), and why any refusal had
no suggestion.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from fastapi.testclient import TestClient

from bench.common.datasets import load_footprints, required_data_root
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.fleet import crossing_missions
from planner import UAVConfig, build_map
from service.app.clock import Clock
from service.app.settings import Settings
from service.main import create_app

__all__ = ["SuggestionRow", "run"]

NOW = 1_800_000_000.0  # the airspace clock, held still
FIRST_DEPARTURE_S = 120.0  # after NOW
REFUSAL_WINDOW_S = 120.0  # the other missions depart within this of the first departure
HELD_AHEAD_S = 86_400.0  # --updates: the intents to change depart a day ahead or later,
HOUR_S = 3_600.0  # each in an hour of its own (within the service's 7 days ahead)


@dataclass
class SuggestionRow:
    """What the bench measured."""

    fleet: int = 0
    fleet_accepted: int = 0
    fleet_delays_s: list[float] = field(default_factory=list)
    missions: int = 0
    planned: int = 0
    accepted_at_once: int = 0
    refused: int = 0
    suggested: int = 0
    suggestions_accepted: int = 0
    lateness: list[float] = field(default_factory=list)
    planning_ms: list[float] = field(default_factory=list)
    refusal_ms: list[float] = field(default_factory=list)
    reasons: Counter[str] = field(default_factory=Counter)
    levels: Counter[float] = field(default_factory=Counter)  # the suggestions' cruise heights
    delayed: int = 0  # suggestions departing later than the refused intent


def _map_body(root: Path) -> dict[str, Any]:
    footprints = load_footprints(root, "hamburg_1km2")
    obstacles = []
    for obstacle in footprints.obstacles:
        for index, part in enumerate(getattr(obstacle.geometry, "geoms", [obstacle.geometry])):
            ring = np.asarray(part.exterior.coords)[:-1].tolist()
            holes = [np.asarray(h.coords)[:-1].tolist() for h in part.interiors]
            obstacles.append({"id": f"{obstacle.id}-{index}", "polygon": ring, "holes": holes})
    origin = {"lon": footprints.frame.lon, "lat": footprints.frame.lat}
    return {
        "bounds": list(footprints.bounds),
        "resolution_m": 1.0,
        "obstacles": obstacles,
        "origin": origin,
    }


def _percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def _plan(
    client: TestClient, map_id: str, start: Any, goal: Any, reasons: Counter[str], **extra: Any
) -> Any:
    body = {"map_id": map_id, "start": list(start), "goal": list(goal), **extra}
    answer = client.post("/v1/plan", json=body)
    if answer.status_code != 200:
        reasons[f"plan {answer.status_code} {answer.json().get('code')}"] += 1
        return None
    return answer.json()


def _intent(plan: dict[str, Any], departure_at: float) -> dict[str, Any]:
    waypoints = [{k: w[k] for k in ("x", "y", "z", "t")} for w in plan["waypoints"]]
    return {"waypoints": waypoints, "departure_at": departure_at}


def _airspace(client: TestClient, map_id: str, city: Any, row: SuggestionRow, count: int) -> None:
    """The fleet's missions, each deconflicted and posted at once."""
    missions = crossing_missions(city, count, 11, UAVConfig())
    url = f"/v1/airspace/{map_id}/intents"
    for mission in missions:
        departure = NOW + FIRST_DEPARTURE_S + mission.departure_s
        plan = _plan(
            client,
            map_id,
            mission.start,
            mission.goal,
            row.reasons,
            deconflict=True,
            departure_at=departure,
        )
        row.fleet += 1
        if plan is None:
            continue
        posted = client.post(url, json=_intent(plan, plan["departure_at"]))
        row.fleet_accepted += posted.status_code == 201
        if posted.status_code != 201:
            row.reasons[f"deconflicted plan posted: {posted.status_code}"] += 1
        row.fleet_delays_s.append(plan["departure_at"] - departure)


def _held(client: TestClient, url: str, body: dict[str, Any], row: SuggestionRow) -> Any:
    """An intent of ``body``'s path held far ahead (its own hour), to be changed; None if not."""
    later = {**body, "departure_at": NOW + HELD_AHEAD_S + HOUR_S * row.planned}
    held = client.post(url, json=later)
    if held.status_code != 201:
        row.reasons[f"intent to change posted: {held.status_code}"] += 1
        return None
    return held.json()


def _sent(client: TestClient, url: str, suggestion: dict[str, Any]) -> Any:
    """The suggestion sent at once: a creation's posted, a change's PUT to its intent."""
    target = suggestion.get("intent_id")
    if target is None:
        return client.post(url, json=suggestion["body"])
    return client.put(f"{url}/{target}", json=suggestion["body"])


def _refusals(
    client: TestClient, map_id: str, city: Any, row: SuggestionRow, count: int, updates: bool
) -> None:
    """Other missions planned alone and sent; each refused one's suggestion sent at once.

    ``updates``: each is sent as the change of an intent of the same path held far ahead
    (``PUT`` with its ovn), not posted.
    """
    uav = UAVConfig()
    pairs = sample_pairs(city, count, 29, required_m=uav.required_clearance_m, open_space=False)
    departures = np.random.default_rng(29).uniform(0.0, REFUSAL_WINDOW_S, len(pairs))
    url = f"/v1/airspace/{map_id}/intents"
    for (start, goal), offset in zip(pairs, departures, strict=True):
        row.missions += 1
        plan = _plan(client, map_id, start, goal, row.reasons)
        if plan is None or not plan["reached"]:
            continue
        row.planned += 1
        departure = NOW + FIRST_DEPARTURE_S + float(offset)
        body = _intent(plan, departure)
        held = _held(client, url, body, row) if updates else None
        if updates and held is None:
            continue
        started = time.perf_counter()
        if held is None:
            posted = client.post(url, json=body)
        else:
            posted = client.put(f"{url}/{held['intent_id']}", json={"ovn": held["ovn"], **body})
        if posted.status_code in (200, 201):
            row.accepted_at_once += 1
            continue
        row.refusal_ms.append((time.perf_counter() - started) * 1e3)
        row.refused += 1
        problem = posted.json()
        suggestion = problem.get("suggestion")
        if suggestion is None:
            row.reasons[str(problem.get("suggestion_reason"))[:90]] += 1
            continue
        row.suggested += 1
        row.planning_ms.append(suggestion["planning_ms"])
        row.levels[suggestion["body"]["waypoints"][0]["z"]] += 1
        row.delayed += suggestion["body"]["departure_at"] > departure
        flight_s = plan["waypoints"][-1]["t"]
        row.lateness.append((suggestion["arrival_at"] - departure) / flight_s - 1.0)
        again = _sent(client, url, suggestion)
        row.suggestions_accepted += again.status_code in (200, 201)
        if again.status_code not in (200, 201):
            row.reasons[f"suggestion sent: {again.status_code} {again.json().get('code')}"] += 1


def run(
    root: Path, *, fleet: int = 50, missions: int = 120, updates: bool = False
) -> SuggestionRow:
    """The airspace of ``fleet`` deconflicted plans, then ``missions`` solo plans sent.

    ``updates``: each solo plan as the change of an intent held far ahead, not a new one.
    """
    body = _map_body(root)
    footprints = load_footprints(root, "hamburg_1km2")
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    row = SuggestionRow()
    with tempfile.TemporaryDirectory() as state:
        settings = Settings(state_dir=Path(state), max_map_body_bytes=64 * 2**20)
        app = create_app(settings, clock=Clock(unix_s=lambda: NOW))
        with TestClient(app) as client:
            while client.get("/readyz").status_code != 200:
                time.sleep(0.1)
            registered = client.post("/v1/maps", json=body)
            map_id = registered.json()["map_id"]
            _airspace(client, map_id, city, row, fleet)
            _refusals(client, map_id, city, row, missions, updates)
    return row


def _report(row: SuggestionRow) -> str:
    share = row.suggestions_accepted / row.refused if row.refused else float("nan")
    delays = row.fleet_delays_s
    lines = [
        f"airspace: {row.fleet_accepted} of {row.fleet} deconflicted fleet plans accepted at "
        f"once; departure delays median {statistics.median(delays) if delays else 0:.1f} s, "
        f"max {max(delays, default=0):.1f} s, {sum(d > 0 for d in delays)} delayed",
        f"refusals: {row.missions} missions, {row.planned} planned alone, "
        f"{row.accepted_at_once} accepted as they were, {row.refused} refused",
        f"suggestions: {row.suggested} made, {row.suggestions_accepted} accepted when posted at "
        f"once ({100 * share:.1f} % of the refused); {row.delayed} depart later; cruise "
        f"heights {', '.join(f'{z:g} m: {n}' for z, n in sorted(row.levels.items()))}",
        "later arrival, share of the refused flight: median "
        f"{100 * _percentile(row.lateness, 50):.1f} %, "
        f"p90 {100 * _percentile(row.lateness, 90):.1f} %, max "
        f"{100 * max(row.lateness, default=float('nan')):.1f} %",
        f"suggestion planning: median {_percentile(row.planning_ms, 50):.0f} ms, p90 "
        f"{_percentile(row.planning_ms, 90):.0f} ms; refused request median "
        f"{_percentile(row.refusal_ms, 50):.0f} ms, p90 {_percentile(row.refusal_ms, 90):.0f} ms",
    ]
    lines += [f"  no suggestion / not accepted ({n}): {why}" for why, n in row.reasons.items()]
    return "\n".join(lines)


def main() -> None:
    """Run the bench and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fleet", type=int, default=50, help="deconflicted missions first")
    parser.add_argument("--missions", type=int, default=120, help="solo plans posted after")
    parser.add_argument(
        "--updates", action="store_true", help="send each solo plan as a PUT of a held intent"
    )
    args = parser.parse_args()
    root = required_data_root()
    print(_report(run(root, fleet=args.fleet, missions=args.missions, updates=args.updates)))


if __name__ == "__main__":
    main()
