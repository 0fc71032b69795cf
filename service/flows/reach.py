"""When a mission may hold airspace: the one time window by which every route reads intents.

A mission departing at ``departure_at`` flies for at most ``flies_s`` (its latest departure's
delay plus the planner's horizon: a deconflicted plan or a suggestion may depart one horizon
later and arrive one more after that, a fleet's last mission its ground delay and a horizon
after its own departure); its volumes hold ``intent_margin_s`` past its arrival and are wider
by the time uncertainty at both ends. Only the intents active at some moment of that window
can meet its volumes or stand in its plan's way, so the suggestion, ``deconflict`` plans and
fleet plans read those alone (:func:`service.flows.airspace_reads.airspace_view` with a
window), all by :func:`window_of`: the same mission reads the same intents on every route.
"""

from __future__ import annotations

from service.app.settings import Settings
from service.flows import convert
from service.schemas import PlannerSettings

__all__ = ["mission_horizon_s", "window_of"]


def mission_horizon_s() -> float:
    """How late after its departure a mission of the default tuning may arrive (seconds).

    It may depart as much later again (its clearing's ``max_delay_s``).
    """
    return convert.planner_config(PlannerSettings(), 0.0).time_aware.horizon_s


def window_of(settings: Settings, departure_at: float, flies_s: float) -> tuple[float, float]:
    """The first and last moment (UNIX seconds) a mission departing then may hold airspace.

    >>> from service.app.settings import Settings
    >>> settings = Settings(intent_time_uncertainty_s=5.0, intent_margin_s=30.0)
    >>> window_of(settings, 1_000.0, 7_200.0)
    (994.0, 8236.0)
    """
    slack_s = settings.intent_time_uncertainty_s + 1.0
    last = departure_at + flies_s + settings.intent_margin_s + slack_s
    return departure_at - slack_s, last
