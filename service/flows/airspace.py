"""Airspace intents of a map: accepted atomically against the active ones, read, queried.

An intent is stored as a strict document (:mod:`service.flows.intent_documents`) under the
map's content id, so every replica sharing the store sees it. It takes the airspace of its
F3548 volumes (made from its waypoints, :mod:`service.flows.intent_making`, or sent as
extents) and expires at their end. Accepting runs the exact 4D check over volumes, with
F3548's priorities (:mod:`service.flows.intent_conflicts`), inside the store's transaction.
Changes and releases, which present the intent's OVN, are :mod:`service.flows.intent_updates`.

Each intent belongs to the tenant (API key name) that made it: only that tenant sees its id,
OVN and version, may change or delete it, or is told which intent a new one meets; the others
see the airspace it takes (:class:`~service.schemas.intent_answers.ReservedAirspace`) and plan
around it as ``reserved-<n>`` (its place in the list's ``others``). Every route reads the
active intents through :mod:`service.flows.airspace_reads`, so they all see the same ones.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

from service.app.registry import lookup_map
from service.app.runtime import Runtime
from service.flows.airspace_reads import (
    TenantView,
    airspace_view,
    readable_intents,
    remember,
    tenant_view,
)
from service.flows.intent_conflicts import Met, conflict_error, conflicts_of, volume_check
from service.flows.intent_documents import StoredIntent, record_of
from service.flows.intent_making import SentFlight, flight_of
from service.flows.intent_views import airspace_json, response_json, response_of
from service.flows.suggestions import PendingSuggestion, Refusal
from service.flows.utm_wire import area_of_interest
from service.maps.cache import MapEntry
from service.problems.errors import UnknownIntentError
from service.schemas.airspace import FlightBody, IntentQuery, IntentRequest
from service.schemas.intent_answers import IntentResponse
from service.utm import first_conflict

__all__ = [
    "accept_intent",
    "airspace_view",
    "get_intent",
    "list_intents",
    "owned_by_id",
    "query_intents",
    "sent_flight",
    "unknown_intent",
]

_log = logging.getLogger("skyroute.service")


def sent_flight(body: FlightBody) -> SentFlight:
    """The flight part of a POST or PUT body."""
    return SentFlight(body.waypoints, body.extents, body.uav, body.departure_at)


def accept_intent(
    runtime: Runtime, map_id: str, body: IntentRequest, tenant: str, arrived_at: float
) -> dict[str, Any]:
    """Store the tenant's intent unless it meets an active one that outranks it (then say which).

    The check runs in the store's transaction over the intents whose extent overlaps the new
    one's (the store's index). A refusal carries what its way out is planned from, by the
    deadline counted from ``arrived_at`` (``time.monotonic``): the caller awaits that through
    :func:`service.flows.suggestions.answered`, with this thread given back. The answer is
    the accepted intent's JSON (:func:`~service.flows.intent_views.response_json`).
    """
    entry = lookup_map(runtime, map_id)
    now = runtime.clock.unix_s()
    flight = flight_of(runtime, entry, sent_flight(body), now)
    intent = flight.new_intent(tenant, body.state, body.priority)
    found: list[Met] = []
    check = volume_check(runtime, entry, intent, found)
    bound = runtime.settings.max_intents_per_tenant
    record = record_of(intent)
    if runtime.store.accept_intent(entry.map_id, record, check, now, bound):
        runtime.metrics.intents.labels(tenant=tenant, outcome="conflict").inc()
        field = "waypoints" if body.waypoints is not None else "extents"
        error = conflict_error(tenant, intent, found[0], field)
        refusal = Refusal(body, intent, tenant)
        error.pending = PendingSuggestion(entry, refusal, arrived_at)  # see suggestions.answered
        raise error
    remember(runtime, entry, record, intent)
    runtime.metrics.intents.labels(tenant=tenant, outcome="accepted").inc()
    _log.info("tenant %s reserved intent %s on map %s", tenant, intent.intent_id, entry.map_id)
    return response_json(entry, map_id, intent, [])


def _list(
    entry: MapEntry,
    map_id: str,
    view: TenantView,
    own: Sequence[StoredIntent],
    others: Sequence[StoredIntent],
) -> dict[str, Any]:
    """The list answer (:class:`IntentList`) as its JSON: written as it is, as the 201 is."""
    return {
        "map_id": map_id,
        "intents": [response_json(entry, map_id, i, conflicts_of(i, view)) for i in own],
        "others": [airspace_json(entry, intent) for intent in others],
    }


def list_intents(runtime: Runtime, map_id: str, tenant: str) -> dict[str, Any]:
    """The tenant's active intents in full, and the airspace the others' take."""
    entry = lookup_map(runtime, map_id)
    view = airspace_view(runtime, entry, tenant)
    return _list(entry, map_id, view, view.own, view.others)


def get_intent(runtime: Runtime, map_id: str, intent_id: str, tenant: str) -> IntentResponse:
    """The tenant's intent, whole, with the conflicts it is in now.

    It is read alone, by id, and then only the intents whose extent overlaps its own (the
    store's index): only those can meet it.
    """
    entry = lookup_map(runtime, map_id)
    intent = owned_by_id(runtime, entry, map_id, intent_id, tenant)
    records = runtime.store.intents_near(entry.map_id, record_of(intent), runtime.clock.unix_s())
    view = tenant_view(tenant, [i for _, i in readable_intents(runtime, entry, records)])
    return response_of(entry, map_id, intent, conflicts_of(intent, view))


def owned_by_id(
    runtime: Runtime, entry: MapEntry, map_id: str, intent_id: str, tenant: str
) -> StoredIntent:
    """The tenant's active intent ``intent_id``, read alone (``map_id``: as the caller named it).

    :class:`UnknownIntentError` when there is none, it is another tenant's, or it cannot be read.
    """
    record = runtime.store.intent_by_id(entry.map_id, intent_id, runtime.clock.unix_s())
    readable = readable_intents(runtime, entry, [] if record is None else [record])
    if not readable or readable[0][1].owner != tenant:
        raise unknown_intent(map_id, intent_id)
    return readable[0][1]


def unknown_intent(map_id: str, intent_id: str) -> UnknownIntentError:
    """The answer for an intent the caller has not, or may not see."""
    return UnknownIntentError(
        f"no active intent {intent_id!r} of yours on map {map_id!r}", field="intent_id"
    )


def query_intents(runtime: Runtime, map_id: str, body: IntentQuery, tenant: str) -> dict[str, Any]:
    """The active intents whose volumes meet the area of interest, as the tenant sees them.

    An area bounded in time reads only the intents active in its window (the store's index).
    """
    entry = lookup_map(runtime, map_id)
    margin = runtime.settings.track_extent_margin_m
    area = area_of_interest(entry, body.area_of_interest, margin)
    now = runtime.clock.unix_s()
    window = None if math.isinf(area.end_s) else (max(area.start_s, now), area.end_s)
    view = airspace_view(runtime, entry, tenant, window)
    own = [i for i in view.own if first_conflict((area,), i.airspace) is not None]
    others = [i for i in view.others if first_conflict((area,), i.airspace) is not None]
    return _list(entry, map_id, view, own, others)
