"""The blocking client, :class:`SkyrouteClient`: one method per endpoint over ``httpx.Client``.

>>> with SkyrouteClient("http://127.0.0.1:8000") as client:  # doctest: +SKIP
...     plan = client.plan((8, 8), (392, 388), map_id="demo", compare=["astar"])
...     plan.metrics.length_m, plan.baselines["astar"].metrics.length_m
(552.0..., 569.7...)
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator, Mapping
from types import TracebackType
from typing import Any, TypeVar

import httpx

from clients.base import DEFAULT_RETRIES, DEFAULT_TIMEOUT, BaseClient, Call, Point
from clients.events import ResumedStream, StreamEvent
from clients.exports import Export
from clients.fleet_calls import Mission, fleet_plan_call
from clients.fleet_results import FleetResult
from clients.intent_calls import (
    Flight,
    Refusal,
    SuggestionWait,
    airspace_call,
    create_intent_call,
    delete_intent_call,
    get_intent_call,
    handed_out_url,
    list_intents_call,
    post_suggestion_call,
    query_intents_call,
    suggestion_of,
    update_intent_call,
)
from clients.intent_results import Airspace, Intent
from clients.map_results import MapDocument, MapSummary
from clients.replan_stream import STREAM_PATH, StreamState, session_start, session_url, stream_body
from clients.results import BatchResult, Plan, Suggestion
from clients.session import ReplanSession
from clients.subscriptions import (
    SubscriptionEvent,
    SubscriptionState,
    subscription_body,
    subscription_path,
)
from clients.utm import Volume4D

__all__ = ["SkyrouteClient"]

T = TypeVar("T")
E = TypeVar("E")  # a stream's events


class SkyrouteClient(BaseClient):
    """A blocking client of the skyroute service.

    Parameters
    ----------
    base_url
        Where the service answers, e.g. ``http://127.0.0.1:8000``.
    api_key
        Sent as ``X-API-Key`` when the service requires one.
    timeout
        Seconds, or an ``httpx.Timeout`` (default: 60 s to read, 5 s to connect).
    retries
        How often a failure to connect is tried again (never a timeout, never an answer).
    transport
        An ``httpx.BaseTransport`` to talk through instead of the network (tests, in-process).
    """

    def __init__(
        self,
        base_url: str,
        api_key: str | None = None,
        timeout: float | httpx.Timeout = DEFAULT_TIMEOUT,
        *,
        retries: int = DEFAULT_RETRIES,
        transport: httpx.BaseTransport | None = None,
    ) -> None:
        super().__init__(base_url, api_key, timeout, retries=retries)
        self._http = httpx.Client(
            base_url=self.base_url,
            headers=self.headers(),
            timeout=self.timeout,
            transport=transport,
        )

    def __enter__(self) -> SkyrouteClient:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Close the connections."""
        self._http.close()

    def send(self, call: Call[T]) -> T:
        """Send one call, retrying failures to connect; its typed result or typed error."""
        attempt = 0
        while True:
            try:
                response = self._http.request(call.method, call.path, json=call.body)
                break
            except httpx.TransportError as error:
                delay_s = self.retry_delay_s(error, attempt)
                if delay_s is None:
                    raise self.transport_error(error) from error
                time.sleep(delay_s)
                attempt += 1
        return self.read_answer(call, response)

    def plan(self, start: Point, goal: Point, **options: Any) -> Plan:
        """Plan from ``start`` to ``goal``.

        ``options``: ``map_id=`` or ``map=`` (one of them), ``algorithm``, ``compare``
        (baseline names), ``uav`` and ``planner`` (dicts of the service's fields),
        ``moving_obstacles`` (tracks), ``departure_at`` and ``authorizations`` (the zones
        that hold): :class:`~clients.plan_bodies.PlanOptions`.
        """
        return self.send(self.plan_call(start, goal, **options))

    def export(self, format: str, start: Point, goal: Point, **options: Any) -> Export:
        """Plan and answer as ``geojson``, ``qgc_plan`` (QGroundControl) or ``wpl`` (MAVLink)."""
        return self.send(self.export_call(format, start, goal, **options))

    def batch(self, pairs: Iterable[Any], **options: Any) -> BatchResult:
        """Plan many ``(start, goal)`` pairs on one map (``map_id=`` or ``map=``)."""
        return self.send(self.batch_call(pairs, **options))

    def register_map(self, map: Mapping[str, Any]) -> MapSummary:
        """Register a map (local or GeoJSON) once; plan on it by its ``map_id``."""
        return self.send(self.register_map_call(map))

    def get_map(self, map_id: str) -> MapDocument:
        """A registered map's summary and canonical content."""
        return self.send(self.get_map_call(map_id))

    def ready(self) -> bool:
        """Whether the service is ready (its planner kernels warm)."""
        return self.send(self.ready_call())

    def fleet_plan(
        self, missions: Iterable[Mission | Mapping[str, Any]], **options: Any
    ) -> FleetResult:
        """Plan many missions on one map, each clear of the others and of the active intents.

        ``options``: ``map_id=`` or ``map=`` (one of them), ``algorithm``, ``planner``,
        ``departure_at`` (UNIX seconds of the fleet clock's zero, default now),
        ``avoid_intents`` (default True) and ``reserve`` (keep every plan as an intent, or
        none: ``.reservation`` says which, each mission's ``.intent`` is its intent).
        """
        return self.send(fleet_plan_call(missions, **options))

    def create_intent(self, map_id: str, waypoints: Flight | None = None, **options: Any) -> Intent:
        """Reserve airspace: a 4D path (a :class:`~clients.Plan` or its ``waypoints``) or extents.

        ``options``: ``extents`` (ASTM F3548 :class:`~clients.utm.Volume4D` values, instead of
        waypoints; on a georeferenced map), ``uav`` (its ``radius_m`` and ``safety_distance_m``
        widen a path's volumes), ``departure_at`` (a path's, UNIX seconds, default now),
        ``state`` (``Accepted`` or ``Activated``) and ``priority``. A conflict with an intent
        of equal or higher priority raises :class:`~clients.errors.IntentConflictError`:
        ``.problem.intent_id`` names it when it is the caller's own, ``.problem.suggestion``
        is the way out (:meth:`post_suggestion`).
        """
        return self.send(create_intent_call(map_id, waypoints, **options))

    def post_suggestion(self, map_id: str, refusal: Refusal, timeout_s: float = 30.0) -> Intent:
        """Send the suggestion of a refusal (an ``IntentConflictError``, its problem, or it).

        A refused creation's is posted as a new intent; a refused update's is PUT to the same
        intent (``suggestion.intent_id``) with the ovn the update presented, still current.
        A refusal answered while its suggestion still planned has it read first
        (:meth:`wait_suggestion`). ``ValueError`` when the refusal has none
        (``problem.suggestion_reason`` says why).
        """
        suggestion = self.wait_suggestion(refusal, timeout_s)
        return self.send(post_suggestion_call(map_id, suggestion))

    def wait_suggestion(self, refusal: Refusal, timeout_s: float = 30.0) -> Suggestion:
        """The refusal's suggestion: the one it carries, or the one at its ``suggestion_url``.

        A refusal answered while its suggestion still planned names where to read it; it is
        read until planned, at most ``timeout_s`` (then ``TimeoutError``). ``ValueError``
        when there is none (the reason says why).
        """
        url = handed_out_url(refusal)
        if url is None:
            return suggestion_of(refusal)
        wait = SuggestionWait(url, timeout_s)
        while (found := self.send(wait.call)) is None:
            time.sleep(wait.pause())
        return found

    def get_intent(self, map_id: str, intent_id: str) -> Intent:
        """One of the caller's intents, whole, with the ``conflicts`` it is in now."""
        return self.send(get_intent_call(map_id, intent_id))

    def update_intent(self, map_id: str, intent_id: str, ovn: str, **changes: Any) -> Intent:
        """Change an intent given its current ``ovn``; its next version (with a new ovn).

        ``changes``: ``waypoints`` (or a plan) or ``extents``, ``uav``, ``departure_at``,
        ``state`` (Accepted -> Activated; Activated <-> Nonconforming; Activated or
        Nonconforming -> Contingent) and ``priority``. A stale ovn raises
        :class:`~clients.errors.StaleOvnError` (``.problem.current_version``); a conflict
        :class:`~clients.errors.IntentConflictError`, whose ``.problem.suggestion`` (new
        waypoints only) is the change to make instead (:meth:`post_suggestion`).
        """
        return self.send(update_intent_call(map_id, intent_id, ovn, **changes))

    def list_intents(self, map_id: str) -> tuple[Intent, ...]:
        """The active intents of this API key on the map, ordered by id."""
        return self.send(list_intents_call(map_id))

    def airspace(self, map_id: str) -> Airspace:
        """The map's active intents: this key's own, and the airspace other keys' take."""
        return self.send(airspace_call(map_id))

    def query_intents(self, map_id: str, area: Volume4D | Mapping[str, Any]) -> Airspace:
        """The active intents whose volumes meet ``area`` (an F3548 Volume4D), as a listing."""
        return self.send(query_intents_call(map_id, area))

    def delete_intent(self, map_id: str, intent_id: str, ovn: str) -> None:
        """Release an intent given its current ``ovn`` (``StaleOvnError`` if it changed since).

        :class:`~clients.errors.UnknownIntentError` if it is not active (or not the caller's).
        """
        self.send(delete_intent_call(map_id, intent_id, ovn))

    def subscribe(
        self,
        map_id: str,
        area: Volume4D | Mapping[str, Any],
        *,
        last_event_id: str | None = None,
    ) -> Iterator[SubscriptionEvent]:
        """Watch an area and time (an F3548 Volume4D): every intent created, changed, deleted.

        The typed events of ``POST .../subscriptions/stream``: :class:`~clients.subscriptions.
        Subscribed` (or ``Gap``) first, then ``IntentChanged``, until ``Expired`` (an area
        without ``time_end`` never expires: stop iterating to end it). A broken connection, or
        a service shutting down, is resumed with ``Last-Event-ID`` (``last_event_id`` starts
        after that event), so no change is missed or repeated.
        """
        state = SubscriptionState(self, map_id, last_event_id)
        yield from self._follow(subscription_path(map_id), subscription_body(area), state)

    def replan_stream(
        self, start: Point, goal: Point, *, last_event_id: str | None = None, **options: Any
    ) -> Iterator[StreamEvent]:
        """Fly the plan while obstacles move: the typed events of ``POST /v1/replan/stream``.

        ``options``: those of :meth:`plan`, ``moving_obstacles`` (the true tracks) and
        ``simulation`` (``dt_s``, ``horizon_s``, ``observe``, ``realtime``, ...). Ends after
        the ``done`` event; an ``error`` event raises its typed problem. A broken connection
        is resumed with ``Last-Event-ID`` (``last_event_id`` starts after that event).
        """
        state = StreamState(self, last_event_id)
        yield from self._follow(STREAM_PATH, stream_body(start, goal, **options), state)

    def _follow(self, path: str, body: dict[str, Any], state: ResumedStream[E]) -> Iterator[E]:
        """The events of a resumable SSE stream: a connection, and the next where it broke."""
        while True:
            error: httpx.TransportError | None = None
            try:
                headers = state.request_headers()
                with self._http.stream("POST", path, json=body, headers=headers) as answer:
                    if not answer.is_success:
                        answer.read()
                        self.raise_for_answer(answer)
                    for line in answer.iter_lines():
                        event = state.take(line)
                        if event is not None:
                            yield event
                        if state.done:
                            return
                        if state.reconnect:
                            break
            except httpx.TransportError as broken:
                error = broken
            time.sleep(state.delay_after_break(error))

    def replan_session(self, start: Point, goal: Point, **options: Any) -> ReplanSession:
        """A live session on ``WS /v1/replan/ws`` (options as :meth:`plan`); ``.plan`` is set."""
        timeout_s = self.timeout.connect or 10.0
        message = session_start(start, goal, **options)
        return ReplanSession(session_url(self.base_url), message, self.headers(), timeout_s)
