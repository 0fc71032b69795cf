"""A suggestion still planning when another check arrives: the 409 now, the suggestion later.

A refusal whose suggestion is being planned in the lane waits for it on the event loop while
no other intent check arrives at the process: a dispatcher that posts one intent at a time
gets the suggestion in the 409, as ever. Once another check arrives
(:class:`~service.app.suggestion_lane.CheckArrivals`), the refusal stops waiting: it is
answered at once with ``suggestion`` null and ``suggestion_url``, the lane plans on, and what
it plans is kept in the state store (``intent_suggestion_keep_s``), where every replica finds
it: ``GET /v1/airspace/{map_id}/suggestions/{suggestion_id}`` (:func:`kept_suggestion`) hands
it to the tenant whose refusal it is, ``"planning"`` until then.

So while checks come in, no refusal's answer waits for its plan (the plan still shares the
process's cores and interpreter lock with them), and a suggestion that was started is not lost.
The URL is a path from the service's root, as the 201's ``Location`` is.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import orjson

from service.app.runtime import Runtime
from service.problems.bodies import problem_for
from service.problems.errors import StoreUnavailableError, UnknownSuggestionError
from service.schemas.suggestions import IntentSuggestion, KeptSuggestion

__all__ = [
    "HANDED_OUT_REASON",
    "Handed",
    "Suggested",
    "kept_suggestion",
    "suggestion_path",
    "waited",
    "why_not",
]

Suggested = tuple[IntentSuggestion | None, str | None]
Handed = tuple[IntentSuggestion | None, str | None, str | None]  # ... and its suggestion_url

HANDED_OUT_REASON = (
    "still planning when another check arrived, so this refusal was answered at once: GET "
    "suggestion_url for the suggestion (or why there is none)"
)
_FAILED_REASON = (
    "no suggestion (internal_error): the service failed to plan it; the failure has been logged"
)
_MARK_WAIT_S = 10.0  # the most the lane waits for the refusal's "planning" mark to be written
_log = logging.getLogger("skyroute.service")

State = Literal["planning", "planned", "failed"]


def why_not(error: Exception) -> str:
    """Why a refusal has no suggestion: the problem code and message of what failed."""
    return f"no suggestion ({problem_for(error).code}): {error}"


def suggestion_path(map_id: str, suggestion_id: str) -> str:
    """Where a suggestion handed out later is read."""
    return f"/v1/airspace/{map_id}/suggestions/{suggestion_id}"


@dataclass(frozen=True)
class _Keeping:
    """Whose suggestion is kept under which id, and for how long once planned."""

    runtime: Runtime
    map_id: str
    tenant: str
    suggestion_id: str

    def keep(self, state: State, suggested: Suggested, keep_s: float) -> None:
        suggestion, reason = suggested
        document = {
            "map_id": self.map_id,
            "tenant": self.tenant,
            "state": state,
            "suggestion": None if suggestion is None else suggestion.model_dump(mode="json"),
            "suggestion_reason": reason,
        }
        now = self.runtime.clock.unix_s()
        self.runtime.store.keep_suggestion(
            self.suggestion_id, orjson.dumps(document), now + keep_s, now
        )


class _HandOff:
    """Who takes the lane's result: the waiting refusal, or (once it went) the store.

    The lane calls :meth:`finish`; the refusal that stops waiting calls :meth:`detach`, then
    :meth:`marked` once its ``"planning"`` mark is written (the result is kept after it, never
    under it) or :meth:`abandon` when the mark could not be written.
    """

    def __init__(self, keeping: _Keeping) -> None:
        self._keeping = keeping
        self._lock = threading.Lock()
        self._result: Suggested | None = None
        self._detached = False
        self._abandoned = False
        self._marked = threading.Event()

    def run(self, plan: Callable[[], Suggested]) -> Suggested:
        """``plan()``, its result to whoever takes it; a failure leaves a detached one failed."""
        try:
            result = plan()
        except Exception:
            _log.exception("a suggestion's planning failed")
            self.finish((None, _FAILED_REASON))
            raise
        return self.finish(result)

    def finish(self, result: Suggested) -> Suggested:
        with self._lock:
            if not self._detached:
                self._result = result
                return result
        self._marked.wait(_MARK_WAIT_S)
        if not self._abandoned:
            self._keep(result)
        return result

    def _keep(self, result: Suggested) -> None:
        """Keep a detached refusal's result for its ``suggestion_url``, counted by outcome."""
        runtime, planned = self._keeping.runtime, result[0] is not None
        try:
            keep_s = runtime.settings.intent_suggestion_keep_s
            self._keeping.keep("planned" if planned else "failed", result, keep_s)
            outcome = "planned_later" if planned else "failed_later"
        except StoreUnavailableError as error:
            _log.warning("a suggestion handed out later was lost: %s", error)
            outcome = "lost"
        runtime.metrics.suggestions.labels(outcome=outcome).inc()

    def detach(self) -> Suggested | None:
        """The result if the lane has given it already, else None (the store takes it)."""
        with self._lock:
            if self._result is None:
                self._detached = True
            return self._result

    def marked(self) -> None:
        self._marked.set()

    def abandon(self) -> None:
        self._abandoned = True
        self._marked.set()


async def waited(
    runtime: Runtime, map_id: str, tenant: str, plan: Callable[[], Suggested]
) -> Handed:
    """``plan()`` in the lane (entered by the caller), waited for until another check arrives.

    Then the refusal's answer says where the suggestion will be: the lane's result goes to
    the store, under a ``"planning"`` mark written first (for as long as the suggestion's
    deadline, then ``intent_suggestion_keep_s``).
    """
    settings = runtime.settings
    keeping = _Keeping(runtime, map_id, tenant, uuid.uuid4().hex)
    hand_off = _HandOff(keeping)
    planned = runtime.suggestion_lane.submit(lambda: hand_off.run(plan))
    arrival = runtime.check_arrivals.watch()
    try:
        either: set[asyncio.Future[Any]] = {planned, arrival}
        await asyncio.wait(either, return_when=asyncio.FIRST_COMPLETED)
    finally:
        runtime.check_arrivals.forget(arrival)
    if planned.done():
        return (*planned.result(), None)  # raises what the planning raised
    result = hand_off.detach()
    if result is not None:
        return (*result, None)
    keep_s = settings.intent_suggestion_deadline_s + settings.intent_suggestion_keep_s
    try:  # on the loop's default executor: not behind the checks' threads (runtime.run)
        await asyncio.get_running_loop().run_in_executor(
            None, keeping.keep, "planning", (None, None), keep_s
        )
    except StoreUnavailableError as error:
        hand_off.abandon()
        return None, why_not(error), None
    except BaseException:  # the request went away: nobody learns where it would be
        hand_off.abandon()
        raise
    hand_off.marked()
    return None, HANDED_OUT_REASON, suggestion_path(map_id, keeping.suggestion_id)


def kept_suggestion(
    runtime: Runtime, map_id: str, suggestion_id: str, tenant: str
) -> KeptSuggestion:
    """The suggestion kept under that id for this tenant on this map (404 otherwise)."""
    document = runtime.store.read_suggestion(suggestion_id, runtime.clock.unix_s())
    kept = orjson.loads(document) if document is not None else None
    if kept is None or kept.get("map_id") != map_id or kept.get("tenant") != tenant:
        raise UnknownSuggestionError(
            f"no suggestion {suggestion_id!r} of yours on map {map_id!r}: it was never handed "
            "out, its time to be kept has passed, or it is another API key's",
            field="suggestion_id",
        )
    return KeptSuggestion(
        suggestion_id=suggestion_id,
        state=kept["state"],
        suggestion=kept["suggestion"],
        suggestion_reason=kept["suggestion_reason"],
    )
