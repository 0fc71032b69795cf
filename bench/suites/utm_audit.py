"""The UTM intents bench's own checks of the airspace: nothing lost, no accepted conflict.

Independent of the service's volumes: the intents each replica lists are read back as the
planner's motions (their stored paths, from lon/lat to the map's local metres, held until they
expire) and every pair whose spans overlap is checked exactly with
:func:`planner.fleet.airspace.conflict_between` (closest approach against the radii and the
larger safety distance). Volumes are wider than that separation (radius + safety distance +
the position uncertainty, windows widened by the time uncertainty), so two accepted intents
whose motions conflict are always a pair the service should have refused.
"""

from __future__ import annotations

import http.client
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.common.service_process import Server
from bench.suites.utm_load import TIMEOUT_S, intents_path
from planner import LocalFrame, Motion, TimedPath, conflict_between

__all__ = ["Audit", "audit", "conflicts_in_time", "listed_intents", "motions_of"]

_READS_PER_SERVER = 2  # fresh connections per server: each may reach another of its workers


@dataclass(frozen=True)
class Audit:
    """What the replicas list against what was accepted."""

    listed: int  # the fewest intents one read listed
    lost: int  # accepted (201) but missing from a read (the most any read missed)
    phantoms: int  # listed but never answered 201
    conflicting_pairs: int  # accepted pairs whose motions conflict
    pairs_checked: int


def listed_intents(server: Server, map_id: str) -> list[dict[str, Any]]:
    """The intents ``GET .../intents`` lists (the caller's own: one tenant here)."""
    conn = http.client.HTTPConnection(server.host, server.port, TIMEOUT_S)
    try:
        conn.request("GET", intents_path(map_id))
        answer = conn.getresponse()
        content = answer.read()
    finally:
        conn.close()
    if answer.status != 200:
        raise RuntimeError(f"GET intents answered {answer.status}: {content[:300]!r}")
    intents: list[dict[str, Any]] = json.loads(content)["intents"]
    return intents


def motions_of(
    intents: Iterable[dict[str, Any]], frame: LocalFrame, epoch_s: float
) -> list[Motion]:
    """Listed intents with a path as motions in local metres, held until they expire."""
    motions = []
    for intent in intents:
        waypoints = intent.get("waypoints")
        if not waypoints:
            continue
        lon = np.array([w["x"] for w in waypoints], dtype=float)
        lat = np.array([w["y"] for w in waypoints], dtype=float)
        xs, ys = frame.to_local(lon, lat)
        times = [intent["departure_at"] + w["t"] - epoch_s for w in waypoints]
        path = TimedPath(np.column_stack([xs, ys]), times).held_until(
            intent["expires_at"] - epoch_s
        )
        radius, safety = intent["radius_m"], intent["safety_distance_m"]
        motions.append(Motion(intent["intent_id"], radius, safety, path))
    return motions


def conflicts_in_time(motions: Sequence[Motion]) -> tuple[int, int]:
    """(conflicting pairs, pairs checked) among motions whose time spans overlap."""
    ordered = sorted(motions, key=lambda m: m.start_s)
    found = checked = 0
    for i, first in enumerate(ordered):
        for second in ordered[i + 1 :]:
            if second.start_s > first.end_s:
                break
            checked += 1
            found += conflict_between(first, second) is not None
    return found, checked


def audit(
    servers: Sequence[Server], map_id: str, accepted: set[str], frame: LocalFrame, epoch_s: float
) -> Audit:
    """Read the airspace from every server a few times; count what is lost, extra, in conflict."""
    reads = [listed_intents(server, map_id) for server in servers for _ in range(_READS_PER_SERVER)]
    ids = [{intent["intent_id"] for intent in read} for read in reads]
    conflicts, checked = conflicts_in_time(motions_of(reads[0], frame, epoch_s))
    return Audit(
        listed=min(len(found) for found in ids),
        lost=max(len(accepted - found) for found in ids),
        phantoms=max(len(found - accepted) for found in ids),
        conflicting_pairs=conflicts,
        pairs_checked=checked,
    )
