"""Which moving obstacles a flight can meet in height: a track's band against the UAV's heights.

A plan at a level (``UAVConfig.altitude``) meets only the tracks whose band of heights reaches
the heights it flies, by the one rule of :func:`planner.core.heights.band_reaches` with the
envelope's vertical clearance; a flat plan (no envelope) meets every track. The closed loop,
a live session and a city's timed legs fly flat in plan view at the preferred cruise, their
take-off and landing not timed, so the heights they fly are those from the ground (where
their vertical legs start and end) up to that cruise: a helicopter at 150-300 m does not meet
a UAV cruising at 40 m, a crane from the ground to 30 m does (the UAV climbs past it); they
read their tracks through :func:`tracks_met`. :func:`tracks_in_reach` keeps those a flight at
any level of its envelope could meet (the ground up to its top): where none is left a plan is
made as without them; else :func:`planner.plan` plans at one level among them, each track
met only while the flight is in its band (:mod:`planner.moving.vertical`).
"""

from __future__ import annotations

from collections.abc import Sequence

from planner.core.heights import band_reaches
from planner.core.vehicle import AltitudeConfig
from planner.moving.tracks import Track

__all__ = ["tracks_in_reach", "tracks_met"]


def tracks_met(tracks: Sequence[Track], altitude: AltitudeConfig | None) -> tuple[Track, ...]:
    """The tracks a flight in ``altitude``'s envelope can meet (all of them if flat).

    >>> heli = Track.constant_velocity("heli", 5.0, 0.0, (0, 0), (1, 0), z_min_m=150, z_max_m=300)
    >>> crane = Track.from_samples("crane", 3.0, [(0.0, (9, 9))], z_max_m=30)
    >>> [t.id for t in tracks_met([heli, crane], AltitudeConfig(cruise_m=40))]
    ['crane']
    >>> [t.id for t in tracks_met([heli, crane], AltitudeConfig(max_m=200, cruise_m=148))]
    ['heli', 'crane']
    >>> [t.id for t in tracks_met([heli, crane], None)]
    ['heli', 'crane']
    """
    if altitude is None:
        return tuple(tracks)
    return _reaching(tracks, altitude.preferred_cruise_m, altitude.vertical_clearance_m)


def tracks_in_reach(tracks: Sequence[Track], altitude: AltitudeConfig | None) -> tuple[Track, ...]:
    """The tracks a flight at any level of ``altitude``'s envelope could meet (all if flat).

    >>> heli = Track.from_samples("heli", 5.0, [(0.0, (0, 0))], z_min_m=150, z_max_m=300)
    >>> tracks_in_reach([heli], AltitudeConfig(max_m=120)), tracks_met([heli], None) == (heli,)
    ((), True)
    """
    if altitude is None:
        return tuple(tracks)
    return _reaching(tracks, altitude.max_m, altitude.vertical_clearance_m)


def _reaching(tracks: Sequence[Track], top_m: float, clearance_m: float) -> tuple[Track, ...]:
    """The tracks whose band reaches the heights from the ground up to ``top_m``."""
    return tuple(
        track
        for track in tracks
        if band_reaches(track.z_min_m, track.z_max_m, 0.0, top_m, clearance_m)
    )
