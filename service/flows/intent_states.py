"""An intent's next version: the F3548 state changes allowed, and what each does to its volumes.

Accepted -> Activated; Activated <-> Nonconforming; Activated or Nonconforming -> Contingent;
any state may stay as it is (with new volumes). Any other change is
:class:`~service.problems.intent_errors.InvalidStateTransitionError` (409: it depends on the
intent's state now); ending an intent is deleting it. In Accepted and Activated the new
volumes (if any) are its volumes and it has no off-nominal ones; entering or staying in
Nonconforming or Contingent, the new volumes are its off-nominal ones (without new ones, the
airspace it takes now), and such a version is not checked for conflicts (F3548: it is adjusted
as flown and cannot necessarily deconflict).

>>> allowed("Accepted", "Activated"), allowed("Activated", "Accepted")
(True, False)
"""

from __future__ import annotations

from dataclasses import replace

from service.flows.intent_documents import StoredIntent
from service.flows.intent_making import Flight, new_ovn
from service.problems.intent_errors import InvalidStateTransitionError
from service.schemas.utm import OperationalIntentState as State
from service.utm import reserved_area_time

__all__ = ["OFF_NOMINAL", "allowed", "next_version"]

OFF_NOMINAL = frozenset({State.NONCONFORMING.value, State.CONTINGENT.value})
_NEXT = {
    State.ACCEPTED.value: {State.ACCEPTED.value, State.ACTIVATED.value},
    State.ACTIVATED.value: {
        State.ACTIVATED.value,
        State.NONCONFORMING.value,
        State.CONTINGENT.value,
    },
    State.NONCONFORMING.value: {
        State.NONCONFORMING.value,
        State.ACTIVATED.value,
        State.CONTINGENT.value,
    },
    State.CONTINGENT.value: {State.CONTINGENT.value},
}


def allowed(current: str, wanted: str) -> bool:
    """Whether F3548 lets an intent in state ``current`` go to ``wanted``."""
    return wanted in _NEXT.get(current, set())


def next_version(
    intent: StoredIntent, wanted: str | None, flight: Flight | None, priority: int | None
) -> StoredIntent:
    """The intent's next version: state ``wanted`` (None: as now), new ``flight`` if sent.

    Its version is one more and its OVN new; raises :class:`InvalidStateTransitionError`.
    """
    state = intent.state if wanted is None else wanted
    if not allowed(intent.state, state):
        raise InvalidStateTransitionError(
            f"an intent {intent.state} cannot become {state} (F3548: Accepted -> Activated, "
            "Activated <-> Nonconforming, Activated or Nonconforming -> Contingent)",
            field="state",
        )
    changed = replace(
        intent,
        state=state,
        priority=intent.priority if priority is None else priority,
        version=intent.version + 1,
        ovn=new_ovn(),
    )
    if state in OFF_NOMINAL:
        off_nominal = flight.volumes if flight is not None else intent.airspace
        changed = replace(changed, off_nominal_volumes=off_nominal)
    elif flight is not None:
        changed = replace(
            changed,
            volumes=flight.volumes,
            path=flight.path,
            departure_at=flight.departure_at,
            off_nominal_volumes=(),
        )
    else:
        changed = replace(changed, off_nominal_volumes=())
    if flight is not None and state in OFF_NOMINAL and flight.path is not None:
        changed = replace(changed, path=flight.path, departure_at=flight.departure_at)
    airspace = changed.airspace
    return replace(
        changed,
        expires_at=max(volume.end_s for volume in airspace),
        reserved_m2s=reserved_area_time(airspace),
    )
