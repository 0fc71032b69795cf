"""A fleet's missions in height: each one's cruise envelope, its flat vehicle, the 3D tuning.

A fleet plans flat, each mission flown at one cruise height, as a flat plan's volumes take it
(:func:`service.flows.convert.flat_cruise_m`: ``uav.altitude.cruise_m``, else
``uav.cruise_altitude_m``). The levels it may be moved to are ``uav.altitude``'s band, else
the default envelope's (widened to hold a cruise height outside it), as the airspace's
suggestions try them; its motion's band is the cruise height widened by the intents' vertical
uncertainty (:func:`planner.cruise_band`, as :func:`service.flows.planning.flat_band`).
"""

from __future__ import annotations

from planner import AltitudeConfig, FleetConfig, FleetSeparation
from service.app.settings import Settings
from service.flows import convert
from service.schemas.common import AlgorithmName
from service.schemas.tuning import UAVSettings

__all__ = ["cruise_envelope", "fleet_config", "flat_vehicle"]


def cruise_envelope(uav: UAVSettings) -> AltitudeConfig:
    """The mission's cruise height (its preferred cruise) and the band of levels it may take.

    >>> from service.schemas.tuning import PlanUAVSettings
    >>> envelope = cruise_envelope(PlanUAVSettings(cruise_altitude_m=10))
    >>> envelope.preferred_cruise_m, envelope.min_m, envelope.max_m
    (10.0, 10.0, 120.0)
    >>> given = PlanUAVSettings(altitude={"min_m": 30, "max_m": 60, "cruise_m": 45})
    >>> cruise_envelope(given).preferred_cruise_m, cruise_envelope(given).max_m
    (45.0, 60.0)
    """
    cruise = convert.flat_cruise_m(uav)
    given = convert.altitude_config(uav, at_level=False)
    band = given if given is not None else AltitudeConfig()
    low, high = min(band.min_m, cruise), max(band.max_m, cruise)
    return AltitudeConfig(min_m=low, max_m=high, cruise_m=cruise)


def flat_vehicle(uav: UAVSettings) -> UAVSettings:
    """The vehicle as a flat plan flies it: no envelope, at its cruise height."""
    kept = uav.model_dump(include=set(UAVSettings.model_fields))
    return UAVSettings(**{**kept, "cruise_altitude_m": convert.flat_cruise_m(uav)})


def fleet_config(settings: Settings, algorithm: AlgorithmName) -> FleetConfig:
    """The fleet planner's tuning: the service's hold, budget, separations and level step."""
    step = settings.fleet_level_step_m
    return FleetConfig(
        algorithm=algorithm,
        hold_s=settings.intent_margin_s,
        mission_budget_s=settings.fleet_mission_budget_s,
        separation=FleetSeparation(
            horizontal_m=settings.fleet_horizontal_separation_m,
            vertical_m=settings.fleet_vertical_separation_m,
        ),
        height_uncertainty_m=settings.intent_vertical_uncertainty_m,
        level_step_m=step if step > 0 else None,
    )
