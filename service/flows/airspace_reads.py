"""The one reading of a map's airspace: readable intents, split by tenant, in a time window.

Every route that reads intents (the list, a query, the accept's conflict check, a GET, a
change or a release of one, ``deconflict`` plans, suggestions and fleet plans: the last three
only the intents active in their mission's window, :mod:`service.flows.reach`) reads them
here, so they all see the same ones: the active entries of the store that can be read
(:func:`readable_intents`; one that cannot is skipped with a log line and a count in
``skyroute_unreadable_intents_total``), seen by one tenant (:func:`tenant_view`: its own by id,
the others' as ``reserved-<n>`` in their list order); a view gives its intents' paths as the
planner's motions (:meth:`TenantView.motions`).
"""

from __future__ import annotations

import logging
import threading
from bisect import bisect_left
from collections import OrderedDict
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Generic, TypeVar

import numpy as np

from planner import Motion
from service.app.runtime import Runtime
from service.flows.intent_documents import StoredIntent, UnreadableIntentError, decode
from service.flows.intent_sieve import VolumeLimits, limits_meet, volume_limits
from service.flows.positions import outside_extent
from service.flows.utm_wire import volume_settings
from service.maps.cache import MapEntry
from service.store import IntentExtent, IntentRecord
from service.utm import PRECISION_M, Spans, extent_of

__all__ = [
    "TenantView",
    "airspace_view",
    "readable_intents",
    "readable_near",
    "remember",
    "tenant_view",
]

T = TypeVar("T")
_log = logging.getLogger("skyroute.service")
_RESERVED = "reserved-{}"  # another tenant's intent, by its place in the list's others


def _positions_m(intent: StoredIntent) -> np.ndarray:
    """The positions that span an intent: its path's points, outlines' box corners, circle centres.

    A rectangle (the map's extent) holds an outline exactly when it holds the outline's box.
    """
    points = [] if intent.path is None else list(intent.path.points_m)
    for volume in intent.volumes + intent.off_nominal_volumes:
        if volume.circle is not None:
            points.append((volume.circle.x, volume.circle.y))
        else:
            min_x, min_y, max_x, max_y = volume.box
            points.extend(((min_x, min_y), (max_x, max_y)))
    return np.asarray(points, dtype=float).reshape(-1, 2)


class _Kept(Generic[T]):
    """What was read of documents already, by map, id and document bytes (at most ``size``).

    A document is immutable once stored (a change writes a new document, with a new ovn), so an
    intent read once is the same intent the next time its bytes come back: a refusal or a plan
    that reads a whole airspace decodes only what changed since.
    """

    def __init__(self, size: int) -> None:
        self._size = size
        self._kept: OrderedDict[Hashable, T] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> T | None:
        with self._lock:
            value = self._kept.get(key)
            if value is not None:
                self._kept.move_to_end(key)
            return value

    def has(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._kept

    def put(self, key: Hashable, value: T) -> None:
        with self._lock:
            self._kept[key] = value
            while len(self._kept) > self._size:
                self._kept.popitem(last=False)


_READ = _Kept[StoredIntent](4_096)
_LIMITS = _Kept[VolumeLimits](16_384)  # the sieve's: an array a document, keyed by its hash


def _key(runtime: Runtime, entry: MapEntry, record: IntentRecord) -> Hashable:
    settings = runtime.settings
    margin = settings.track_extent_margin_m
    return (entry.map_id, record.intent_id, record.document, volume_settings(settings), margin)


def remember(runtime: Runtime, entry: MapEntry, record: IntentRecord, intent: StoredIntent) -> None:
    """Keep an intent this process just stored (``record`` is its document) as if read."""
    _READ.put(_key(runtime, entry, record), intent)


def _read(runtime: Runtime, entry: MapEntry, record: IntentRecord) -> StoredIntent | None:
    """The record's intent, or None (logged and counted) when it cannot be used."""
    key = _key(runtime, entry, record)
    kept = _READ.get(key)
    if kept is not None:
        return kept
    settings, margin = volume_settings(runtime.settings), runtime.settings.track_extent_margin_m
    try:
        intent = decode(record.document, settings)
        if intent.intent_id != record.intent_id:
            raise UnreadableIntentError("its document names another intent")
        if outside_extent(entry, _positions_m(intent), margin).any():
            raise UnreadableIntentError("a waypoint or a volume lies off the map")
    except UnreadableIntentError as why:
        runtime.metrics.unreadable_intents.inc()
        _log.warning(
            "skipped unreadable intent %r on map %s: %s", record.intent_id, entry.map_id, why
        )
        return None
    _READ.put(key, intent)
    return intent


def readable_intents(
    runtime: Runtime, entry: MapEntry, records: Sequence[IntentRecord]
) -> list[tuple[IntentRecord, StoredIntent]]:
    """The records that hold a usable intent, each with it; the others are skipped."""
    pairs = [(record, _read(runtime, entry, record)) for record in records]
    return [(record, intent) for record, intent in pairs if intent is not None]


def readable_near(
    runtime: Runtime, entry: MapEntry, records: Sequence[IntentRecord], spans: Spans
) -> list[tuple[IntentRecord, StoredIntent]]:
    """The readable intents among ``records`` whose volumes may meet volumes of ``spans``.

    One read already is kept; one not read yet is decoded only if its document's volumes may
    meet them (:mod:`service.flows.intent_sieve`; that reading is kept too: an array a
    document), so a neighbour that cannot is never decoded. Sifted again by the caller's exact
    check.
    """
    near = [record for record in records if _may_meet(runtime, entry, record, spans)]
    return readable_intents(runtime, entry, near)


def _may_meet(runtime: Runtime, entry: MapEntry, record: IntentRecord, spans: Spans) -> bool:
    if _READ.has(_key(runtime, entry, record)):
        return True
    document = record.document
    key = (entry.map_id, record.intent_id, len(document), hash(document))
    limits = _LIMITS.get(key)
    if limits is None:
        limits = volume_limits(document)
        _LIMITS.put(key, limits)
    return limits_meet(limits, spans)


@dataclass(frozen=True)
class TenantView:
    """The airspace as one tenant sees it: its own intents (by id) and the others'.

    ``others`` are ordered by departure, then expiry: the order of a list's ``others``.
    """

    tenant: str
    own: tuple[StoredIntent, ...]
    others: tuple[StoredIntent, ...]

    def label(self, intent: StoredIntent) -> str:
        """The intent's id if it is the tenant's own, else ``reserved-<n>`` (n from 1).

        ``n`` is its place among the others, or the place it would take (one released since).
        """
        if intent.owner == self.tenant:
            return intent.intent_id
        return _RESERVED.format(bisect_left(self._others_listed, _listed(intent)) + 1)

    @cached_property
    def _others_listed(self) -> list[tuple[float, float, str]]:
        """The others' places, in order (a label is one search, not a count over them all)."""
        return sorted(_listed(other) for other in self.others)

    def without(self, intent_id: str) -> TenantView:
        """The same airspace but for the tenant's own intent ``intent_id`` (being replaced)."""
        return replace(self, own=tuple(i for i in self.own if i.intent_id != intent_id))

    @cached_property
    def _extents(self) -> np.ndarray:
        """Every intent's extent (own, then others'): rows of x, y lows and highs, window."""
        everyone = (*self.own, *self.others)
        return np.array([extent_of(i.airspace) for i in everyone], dtype=float).reshape(-1, 6)

    def near(self, intent: StoredIntent) -> list[StoredIntent]:
        """The intents (own, then others') whose extent comes within PRECISION_M of its own.

        Only these can meet it (:func:`service.utm.first_conflict` sifts by the same boxes).
        """
        if not self.own and not self.others:
            return []
        x0, y0, x1, y1, start, end = extent_of(intent.airspace)
        e, pad = self._extents, PRECISION_M
        close = (
            (e[:, 0] <= x1 + pad)
            & (x0 - pad <= e[:, 2])
            & (e[:, 1] <= y1 + pad)
            & (y0 - pad <= e[:, 3])
            & (e[:, 4] < end)
            & (start < e[:, 5])
        )
        everyone = (*self.own, *self.others)
        return [everyone[i] for i in np.flatnonzero(close)]

    def motions(self, epoch_s: float) -> list[Motion]:
        """Every intent with a path as a motion on a clock whose zero is ``epoch_s``, labelled.

        An intent sent as extents has no path: it is not among them (yet).
        """
        own = [intent.motion(epoch_s) for intent in self.own]
        others = [
            intent.motion(epoch_s, _RESERVED.format(n))
            for n, intent in enumerate(self.others, start=1)
        ]
        return [motion for motion in own + others if motion is not None]


def _listed(intent: StoredIntent) -> tuple[float, float, str]:
    """Where another tenant's intent stands in a list's ``others``."""
    return intent.departure_at, intent.expires_at, intent.intent_id


def tenant_view(tenant: str, intents: Sequence[StoredIntent]) -> TenantView:
    """Split ``intents`` (in the store's order, by id) into the tenant's and the others'."""
    others = sorted((i for i in intents if i.owner != tenant), key=_listed)
    return TenantView(tenant, tuple(i for i in intents if i.owner == tenant), tuple(others))


_EVERYWHERE_M = 1e15  # a window's box: the whole plane


def airspace_view(
    runtime: Runtime, entry: MapEntry, tenant: str, window: tuple[float, float] | None = None
) -> TenantView:
    """The map's active, readable intents as the tenant sees them.

    With ``window`` (UNIX seconds, first and last) only those whose extent is active at some
    moment of it, read through the store's index (every intent stored without an extent too).
    """
    now = runtime.clock.unix_s()
    if window is None:
        records = runtime.store.active_intents(entry.map_id, now)
    else:
        reach = IntentExtent(
            -_EVERYWHERE_M, -_EVERYWHERE_M, _EVERYWHERE_M, _EVERYWHERE_M, window[0]
        )
        near = IntentRecord("", window[1], b"", reach)
        records = runtime.store.intents_near(entry.map_id, near, now)
    return tenant_view(tenant, [intent for _, intent in readable_intents(runtime, entry, records)])
