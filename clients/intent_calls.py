"""The calls of airspace intents: their request bodies and how to read their answers.

Both clients send these :class:`~clients.base.Call` values. An intent's flight is either a
4D path, ``waypoints`` (a :class:`~clients.results.Plan`, whose waypoints are sent as they
came, or :class:`~clients.results.Waypoint` values or ``{"x", "y", "t"}`` mappings, ``z``
optional), or ASTM F3548 ``extents`` (:class:`~clients.utm.Volume4D` values or their JSON):
never both. A change (``PUT``) and a deletion present the intent's current ``ovn``.

>>> intent_body([Waypoint(8, 8, 0), {"x": 58, "y": 8, "t": 12.5}], uav={"radius_m": 0.5})
{'waypoints': [{'x': 8, 'y': 8, 't': 0}, {'x': 58, 'y': 8, 't': 12.5}], 'uav': {'radius_m': 0.5}}
>>> change_body("ovn-1", state="Activated")
{'ovn': 'ovn-1', 'state': 'Activated'}
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from typing import Any
from urllib.parse import quote

from clients.base import Call, answer_json
from clients.errors import ProblemError
from clients.intent_results import Airspace, Intent
from clients.results import Plan, Problem, Suggestion, Waypoint
from clients.utm import State, Volume4D

__all__ = [
    "SUGGESTION_POLL_S",
    "Extents",
    "Flight",
    "Refusal",
    "SuggestionWait",
    "airspace_call",
    "change_body",
    "create_intent_call",
    "delete_intent_call",
    "get_intent_call",
    "handed_out_url",
    "intent_body",
    "json_copy",
    "kept_suggestion_call",
    "list_intents_call",
    "post_suggestion_call",
    "query_intents_call",
    "suggestion_of",
    "update_intent_call",
]

SUGGESTION_POLL_S = 0.25  # how often a client reads a suggestion still planning
Flight = Plan | Iterable[Waypoint | Mapping[str, Any]]
Extents = Iterable[Volume4D | Mapping[str, Any]]


def _flight(waypoints: Flight | None, extents: Extents | None) -> dict[str, Any]:
    """``{"waypoints": ...}`` or ``{"extents": ...}`` (or nothing when neither is given)."""
    if waypoints is not None and extents is not None:
        raise ValueError("give waypoints (or a plan) or extents, not both")
    if waypoints is not None:
        points = waypoints.waypoints if isinstance(waypoints, Plan) else waypoints
        return {"waypoints": [w.to_json() if isinstance(w, Waypoint) else dict(w) for w in points]}
    if extents is not None:
        return {"extents": [v.to_json() if isinstance(v, Volume4D) else dict(v) for v in extents]}
    return {}


def _options(
    uav: Mapping[str, Any] | None,
    departure_at: float | None,
    state: State | str | None,
    priority: int | None,
) -> dict[str, Any]:
    body: dict[str, Any] = {}
    if uav:
        body["uav"] = dict(uav)
    if departure_at is not None:
        body["departure_at"] = float(departure_at)
    if state is not None:
        body["state"] = str(State(state))
    if priority is not None:
        body["priority"] = int(priority)
    return body


def intent_body(
    waypoints: Flight | None = None,
    *,
    extents: Extents | None = None,
    uav: Mapping[str, Any] | None = None,
    departure_at: float | None = None,
    state: State | str | None = None,
    priority: int | None = None,
) -> dict[str, Any]:
    """The JSON body of ``POST /v1/airspace/{map_id}/intents`` (waypoints or extents)."""
    if waypoints is None and extents is None:
        raise ValueError("an intent needs waypoints (or a plan) or extents")
    return {**_flight(waypoints, extents), **_options(uav, departure_at, state, priority)}


def change_body(
    ovn: str,
    *,
    waypoints: Flight | None = None,
    extents: Extents | None = None,
    uav: Mapping[str, Any] | None = None,
    departure_at: float | None = None,
    state: State | str | None = None,
    priority: int | None = None,
) -> dict[str, Any]:
    """The JSON body of ``PUT .../intents/{intent_id}``: what changes, and the current ovn."""
    changes = {**_flight(waypoints, extents), **_options(uav, departure_at, state, priority)}
    return {"ovn": str(ovn), **changes}


def _intents_path(map_id: str) -> str:
    return f"/v1/airspace/{quote(map_id, safe='')}/intents"


def _intent_path(map_id: str, intent_id: str) -> str:
    return f"{_intents_path(map_id)}/{quote(intent_id, safe='')}"


def _read_intent(response: Any) -> Intent:
    return Intent.from_json(answer_json(response))


def create_intent_call(
    map_id: str, waypoints: Flight | None = None, **options: Any
) -> Call[Intent]:
    """``POST .../intents`` (options: those of :func:`intent_body`); 409 ``intent_conflict``."""
    return Call("POST", _intents_path(map_id), _read_intent, intent_body(waypoints, **options))


Refusal = Suggestion | Problem | ProblemError


def _problem_of(refusal: Problem | ProblemError) -> Problem:
    return refusal.problem if isinstance(refusal, ProblemError) else refusal


def suggestion_of(refusal: Refusal) -> Suggestion:
    """The suggestion a refusal carries (``ValueError`` when it has none, and why)."""
    if isinstance(refusal, Suggestion):
        return refusal
    problem = _problem_of(refusal)
    if problem.suggestion is None:
        why = problem.suggestion_reason or f"a {problem.code} problem carries none"
        raise ValueError(f"no suggestion to post: {why}")
    return problem.suggestion


def handed_out_url(refusal: Refusal) -> str | None:
    """Where a refusal answered while its suggestion still planned says to read it, or None."""
    if isinstance(refusal, Suggestion):
        return None
    problem = _problem_of(refusal)
    return problem.suggestion_url if problem.suggestion is None else None


def kept_suggestion_call(url: str) -> Call[Suggestion | None]:
    """``GET`` a 409's ``suggestion_url``: the suggestion, or None while it plans (202).

    ``ValueError`` when it was planned in vain (the service's reason); 404
    ``unknown_suggestion`` once the service no longer keeps it.
    """
    return Call("GET", url, _read_kept, also_ok=(202,))


class SuggestionWait:
    """Reading a suggestion handed out later until it is planned, for at most ``timeout_s``.

    ``call`` reads it (None while it plans); :meth:`pause` is how long to wait before reading
    again, or ``TimeoutError`` once the time is up.
    """

    def __init__(self, url: str, timeout_s: float) -> None:
        self.url, self.timeout_s = url, timeout_s
        self.call = kept_suggestion_call(url)
        self._deadline = time.monotonic() + timeout_s

    def pause(self) -> float:
        """Seconds to wait before reading again (``TimeoutError`` past ``timeout_s``)."""
        if time.monotonic() > self._deadline:
            raise TimeoutError(f"the suggestion at {self.url} still plans after {self.timeout_s} s")
        return SUGGESTION_POLL_S


def _read_kept(response: Any) -> Suggestion | None:
    kept = answer_json(response)
    if kept.get("state") == "planning":
        return None
    if kept.get("suggestion") is None:
        raise ValueError(f"no suggestion to post: {kept.get('suggestion_reason')}")
    return Suggestion.from_json(kept["suggestion"])


def post_suggestion_call(map_id: str, refusal: Refusal) -> Call[Intent]:
    """A refusal's suggestion sent, its body as the service wrote it.

    ``POST .../intents`` for a refused creation; ``PUT .../intents/{intent_id}`` for a refused
    update (its ``intent_id``; the body carries the ovn the update presented).
    """
    suggestion = suggestion_of(refusal)
    body = json_copy(suggestion.body)
    if suggestion.intent_id is not None:
        return Call("PUT", _intent_path(map_id, suggestion.intent_id), _read_intent, body)
    return Call("POST", _intents_path(map_id), _read_intent, body)


def json_copy(value: Any) -> Any:
    """A plain JSON copy of a read-only mapping (a suggestion's body) to send."""
    if isinstance(value, Mapping):
        return {str(key): json_copy(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [json_copy(item) for item in value]
    return value


def get_intent_call(map_id: str, intent_id: str) -> Call[Intent]:
    """``GET .../intents/{intent_id}``: the caller's intent whole (404 ``unknown_intent``)."""
    return Call("GET", _intent_path(map_id, intent_id), _read_intent)


def update_intent_call(map_id: str, intent_id: str, ovn: str, **changes: Any) -> Call[Intent]:
    """``PUT .../intents/{intent_id}`` (changes: those of :func:`change_body`).

    409 ``stale_ovn`` (``problem.current_version``) when ``ovn`` is not current, 409
    ``invalid_state_transition`` for a state change F3548 does not allow, 409
    ``intent_conflict`` (with ``problem.suggestion``, for :func:`post_suggestion_call`) for a
    conflict.
    """
    body = change_body(ovn, **changes)
    return Call("PUT", _intent_path(map_id, intent_id), _read_intent, body)


def delete_intent_call(map_id: str, intent_id: str, ovn: str) -> Call[None]:
    """``DELETE .../intents/{intent_id}?ovn=`` (404 ``unknown_intent``, 409 ``stale_ovn``)."""
    path = f"{_intent_path(map_id, intent_id)}?ovn={quote(ovn, safe='')}"
    return Call("DELETE", path, lambda r: None)


def list_intents_call(map_id: str) -> Call[tuple[Intent, ...]]:
    """``GET .../intents``: the caller's own active intents, ordered by id."""
    return Call("GET", _intents_path(map_id), lambda r: Airspace.from_json(answer_json(r)).intents)


def airspace_call(map_id: str) -> Call[Airspace]:
    """``GET .../intents``: the caller's intents and the others' airspace."""
    return Call("GET", _intents_path(map_id), lambda r: Airspace.from_json(answer_json(r)))


def query_intents_call(map_id: str, area: Volume4D | Mapping[str, Any]) -> Call[Airspace]:
    """``POST .../intents/query``: the active intents whose volumes meet ``area``."""
    body = {"area_of_interest": area.to_json() if isinstance(area, Volume4D) else dict(area)}
    path = f"{_intents_path(map_id)}/query"
    return Call("POST", path, lambda r: Airspace.from_json(answer_json(r)), body)
