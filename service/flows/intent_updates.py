"""Changing and releasing an intent: each presents the intent's OVN (compare-and-set).

A change (new waypoints or extents, another state, another priority) is the intent's next
version (:mod:`service.flows.intent_states`), checked for conflicts as an accept is (unless it
is Nonconforming or Contingent) and written by the store only if the stored OVN is still the
one the caller gave (:meth:`~service.store.StateStore.update_intent`); a release likewise.
A stale OVN is :class:`~service.problems.intent_errors.StaleOvnError` with the current
version; another tenant's intent is, as ever, unknown.

Each reads only what it decides on: the caller's one intent, by id
(:meth:`~service.store.StateStore.intent_by_id`), and a change's conflict check the new
volumes' neighbours in the store's transaction, as an accept's does; never the whole airspace.
"""

from __future__ import annotations

import logging

from service.app.registry import lookup_map
from service.app.runtime import Runtime
from service.flows.airspace import owned_by_id, sent_flight, unknown_intent
from service.flows.airspace_reads import readable_intents
from service.flows.intent_conflicts import Met, conflict_error, volume_check
from service.flows.intent_documents import StoredIntent, record_of, store_ovn
from service.flows.intent_making import flight_of
from service.flows.intent_states import OFF_NOMINAL, next_version
from service.flows.intent_views import response_of
from service.flows.suggestions import PendingSuggestion, Refusal
from service.maps.cache import MapEntry
from service.problems.intent_errors import StaleOvnError
from service.schemas.airspace import IntentChange
from service.schemas.intent_answers import IntentResponse
from service.store import IntentRecord, IntentUpdate

__all__ = ["change_intent", "release_intent"]

_log = logging.getLogger("skyroute.service")


def _stale(runtime: Runtime, entry: MapEntry, current: IntentRecord | None) -> StaleOvnError:
    readable = readable_intents(runtime, entry, [current] if current is not None else [])
    version = readable[0][1].version if readable else 0
    return StaleOvnError(
        f"the ovn given is not the intent's current one: it is at version {version} now "
        "(GET it for its ovn)",
        current_version=version,
    )


def _check_ovn(runtime: Runtime, entry: MapEntry, intent: StoredIntent, ovn: str) -> None:
    if ovn != intent.ovn:
        raise _stale(runtime, entry, record_of(intent))


def change_intent(
    runtime: Runtime,
    map_id: str,
    intent_id: str,
    body: IntentChange,
    tenant: str,
    arrived_at: float,
) -> IntentResponse:
    """The tenant's intent changed as ``body`` asks, if its OVN is still ``body.ovn``.

    A conflict is refused with what its way out is planned from, as an accept's is
    (:func:`service.flows.suggestions.answered` plans it by the deadline counted from
    ``arrived_at``, ``time.monotonic``): the change to ``PUT`` instead, with the same OVN (the
    refusal leaves the intent as it was).
    """
    entry = lookup_map(runtime, map_id)
    now = runtime.clock.unix_s()
    current = owned_by_id(runtime, entry, map_id, intent_id, tenant)
    _check_ovn(runtime, entry, current, body.ovn)
    sent = body.waypoints is not None or body.extents is not None
    flight = flight_of(runtime, entry, sent_flight(body), now) if sent else None
    state = None if body.state is None else body.state.value
    changed = next_version(current, state, flight, body.priority)
    found: list[Met] = []
    check = None if changed.state in OFF_NOMINAL else volume_check(runtime, entry, changed, found)
    expected = store_ovn(body.ovn)
    done = runtime.store.update_intent(
        entry.map_id, intent_id, expected, record_of(changed), check, now
    )
    _raise_unless_updated(runtime, entry, map_id, intent_id, done)
    if done.outcome == "conflict":
        runtime.metrics.intents.labels(tenant=tenant, outcome="conflict").inc()
        field = "waypoints" if body.waypoints is not None else "extents"
        error = conflict_error(tenant, changed, found[0], field)
        refusal = Refusal(body, changed, tenant)
        error.pending = PendingSuggestion(entry, refusal, arrived_at)  # see suggestions.answered
        raise error
    runtime.metrics.intents.labels(tenant=tenant, outcome="changed").inc()
    _log.info(
        "tenant %s changed intent %s on map %s to version %d (%s)",
        tenant,
        intent_id,
        entry.map_id,
        changed.version,
        changed.state,
    )
    return response_of(entry, map_id, changed, [])


def _raise_unless_updated(
    runtime: Runtime, entry: MapEntry, map_id: str, intent_id: str, done: IntentUpdate
) -> None:
    """Raise for a stale OVN or a missing intent; a conflict is the caller's to say."""
    if done.outcome == "stale":
        raise _stale(runtime, entry, done.current)
    if done.outcome == "missing":
        raise unknown_intent(map_id, intent_id)


def release_intent(runtime: Runtime, map_id: str, intent_id: str, ovn: str, tenant: str) -> None:
    """Remove the tenant's intent if its OVN is ``ovn``; unknown (also another's) or stale."""
    entry = lookup_map(runtime, map_id)
    now = runtime.clock.unix_s()
    current = owned_by_id(runtime, entry, map_id, intent_id, tenant)
    _check_ovn(runtime, entry, current, ovn)
    done = runtime.store.release_intent(entry.map_id, intent_id, store_ovn(ovn), now_s=now)
    _raise_unless_updated(runtime, entry, map_id, intent_id, done)
    runtime.metrics.intents.labels(tenant=tenant, outcome="released").inc()
    _log.info("tenant %s released intent %s on map %s", tenant, intent_id, entry.map_id)
