"""The airspace's intents as the planner's moving obstacles: paths as motions, volumes as discs.

An intent posted as waypoints is its path (a :class:`planner.Motion` held until it expires), as
before, unless the caller asks for its volumes (:mod:`service.flows.clearing` does for those a
plan's volumes met). One posted as extents has no path: each of its volumes becomes the discs
that cover its outline (:func:`service.utm.discs_covering`), each disc a track that stands at
its centre only while the volume's window is open, widened by the planning flight's own
volumes' reach in time (:func:`padding_of`), its radius grown by the position uncertainty and
a slack, so that a flight kept off the discs has volumes that clear the intent's.

A fleet sees them as motions with the same discs (:func:`extents_motions`).

A path is on the map only while its volumes may meet the flight's (:func:`path_track`): from
its departure to its expiry, padded by its volumes' time uncertainty and the flight's own
volumes' reach (:func:`padding_of`); before that it comes in from off the map, after it it
leaves, as a disc does. Held at its ends for ever instead (as a fleet's motion is), every
intent planned among would stand on its start and its goal for the whole search: a goal
another intent ends on (a refused flight sent again ends where the one it meets ends) would be
taken for good, and the time-aware search would look at every cell and time before it gave up.

A track cannot appear or vanish: before its first sample it holds the first, after its last
it goes on at its last velocity. So a disc comes in from outside the map along the shortest
way in, at :data:`ENTRY_SPEED_MPS`, arriving as its window opens, and leaves the same way as
it closes (the planner drops a track once it has left the map): the planner sees the disc in
its window and, elsewhere, only a line crossed in a few milliseconds. Heights are not used:
the planner's movers are 2D, so a disc stands at every height, and a plan keeps off a volume
above or below it too (the volumes' check, :mod:`service.flows.clearing`, is exact in 4D).
A fleet's motions carry their heights (:func:`extents_motions`: each disc in its volume's band).
"""

from __future__ import annotations

import threading
from collections.abc import Mapping

import numpy as np

from planner import Bounds, Motion, TimedPath, Track
from service.flows.airspace_reads import TenantView
from service.flows.intent_documents import StoredIntent
from service.utm import Circle, Volume, VolumeSettings, discs_covering, primed

__all__ = [
    "ENTRY_SPEED_MPS",
    "IntentObstacles",
    "extents_motions",
    "in_band",
    "padding_of",
    "path_track",
    "volume_tracks",
]

ENTRY_SPEED_MPS = 10_000.0
"""How fast a disc comes in from outside the map and leaves again (a flash for the planner)."""

_OUTSIDE_M = 10.0  # how far beyond the map (and the disc's reach) a disc waits to come in
_SLACK_M = 0.5  # a disc grows by this beyond the position uncertainty: a flight's outlines
# circumscribe its buffer, so they reach a little further than its centre's clearance


def padding_of(settings: VolumeSettings) -> float:
    """How long before and after a volume's window a flight must keep off it, seconds.

    A volume of the flight covers up to ``max_volume_s`` of its path, in a window widened by
    the time uncertainty: the flight's position at any moment is in volumes open that much
    before and after it.
    """
    return settings.time_uncertainty_s + settings.max_volume_s


def _way_out(disc: Circle, bounds: Bounds) -> tuple[float, float, float]:
    """The unit direction to the nearest side of the map, and how far to go to be off it."""
    sides = (
        (disc.x - bounds.min_x, (-1.0, 0.0)),
        (bounds.max_x - disc.x, (1.0, 0.0)),
        (disc.y - bounds.min_y, (0.0, -1.0)),
        (bounds.max_y - disc.y, (0.0, 1.0)),
    )
    distance, (dx, dy) = min(sides, key=lambda side: side[0])
    return dx, dy, max(distance, 0.0) + disc.radius_m + _OUTSIDE_M


def _disc_samples(
    disc: Circle, window_s: tuple[float, float], bounds: Bounds
) -> list[tuple[float, tuple[float, float]]]:
    """In from off the map, at its centre from ``window_s[0]`` to ``window_s[1]``, out again."""
    opens, closes = window_s
    dx, dy, way_m = _way_out(disc, bounds)
    centre = (disc.x, disc.y)
    travel_s = way_m / ENTRY_SPEED_MPS
    outside = (disc.x + dx * way_m, disc.y + dy * way_m)
    return [
        (opens - travel_s, outside),
        (opens, centre),
        (closes, centre),
        (closes + travel_s, outside),
    ]


def path_track(motion: Motion, safety_distance_m: float, pad_s: float, bounds: Bounds) -> Track:
    """An intent's path as a track that is on the map only from ``pad_s`` before it to after it.

    Its radius is :meth:`planner.Motion.radius_for` a UAV keeping ``safety_distance_m``.
    It comes in from off the map to its first point ``pad_s`` before its departure, holds it,
    flies its path, holds its last point until ``pad_s`` after the motion's end (its expiry),
    then leaves along the shortest way off the map at :data:`ENTRY_SPEED_MPS`.
    """
    radius = motion.radius_for(safety_distance_m)
    path = motion.path
    times, points = path.times_s, path.points
    keep = np.concatenate([[True], np.diff(times) > 0])
    first = Circle(float(points[0, 0]), float(points[0, 1]), radius)
    last = Circle(float(points[-1, 0]), float(points[-1, 1]), radius)
    in_x, in_y, in_m = _way_out(first, bounds)
    out_x, out_y, _ = _way_out(last, bounds)
    opens, closes = float(times[0]) - pad_s, float(times[-1]) + pad_s
    samples: list[tuple[float, tuple[float, float]]] = [
        (opens - in_m / ENTRY_SPEED_MPS, (first.x + in_x * in_m, first.y + in_y * in_m))
    ]
    if pad_s > 0:
        samples.append((opens, (first.x, first.y)))
    samples += [
        (float(t), (float(x), float(y)))
        for t, (x, y) in zip(times[keep], points[keep], strict=True)
    ]
    if pad_s > 0:
        samples.append((closes, (last.x, last.y)))
    leaving = (out_x * ENTRY_SPEED_MPS, out_y * ENTRY_SPEED_MPS)
    return Track.from_samples(motion.id, radius, samples, velocity_after_mps=leaving)


def _disc_track(ident: str, disc: Circle, window_s: tuple[float, float], bounds: Bounds) -> Track:
    """A disc standing at its centre from ``window_s[0]`` to ``window_s[1]``, else off the map."""
    samples = _disc_samples(disc, window_s, bounds)[:3]  # then it goes on at its velocity
    dx, dy, _ = _way_out(disc, bounds)
    leaving = (dx * ENTRY_SPEED_MPS, dy * ENTRY_SPEED_MPS)
    return Track.from_samples(ident, disc.radius_m, samples, velocity_after_mps=leaving)


def _open_discs(
    volumes: tuple[Volume, ...],
    epoch_s: float,
    window_s: tuple[float, float],
    settings: VolumeSettings,
) -> list[tuple[Circle, tuple[float, float]]]:
    """The discs (grown) of every volume open within ``window_s``, each with its padded window."""
    pad = padding_of(settings)
    grow = settings.position_uncertainty_m + _SLACK_M
    first, last = window_s
    windows = [(v.start_s - epoch_s - pad, v.end_s - epoch_s + pad) for v in volumes]
    open_ones = [
        (v, w) for v, w in zip(volumes, windows, strict=True) if w[1] >= first and w[0] <= last
    ]
    primed([volume for volume, _ in open_ones])  # their shapes in one call (a read intent has none)
    discs = []
    for volume, window in open_ones:
        for disc in discs_covering(volume):
            discs.append((Circle(disc.x, disc.y, disc.radius_m + grow), window))
    return discs


def volume_tracks(
    label: str,
    volumes: tuple[Volume, ...],
    epoch_s: float,
    window_s: tuple[float, float],
    bounds: Bounds,
    settings: VolumeSettings,
) -> list[Track]:
    """The discs of every volume open within ``window_s``, on a clock whose zero is ``epoch_s``.

    Every disc's track is named ``label`` (a plan's separations name the intent, once:
    :func:`service.flows.convert.separations_out` keeps the closest).
    """
    return [
        _disc_track(label, disc, window, bounds)
        for disc, window in _open_discs(volumes, epoch_s, window_s, settings)
    ]


def extents_motions(
    view: TenantView,
    bounds: Bounds,
    epoch_s: float,
    window_s: tuple[float, float],
    settings: VolumeSettings,
) -> list[Motion]:
    """The intents sent as extents (no path) as a fleet's motions, on the ``epoch_s`` clock.

    Each disc of a volume open within ``window_s`` comes in from off the map, stands while the
    volume is open (padded as for a plan) and goes out again, in the volume's height band: a
    fleet keeps its separation from it there (in 3D), as :class:`IntentObstacles` makes a
    plan keep it.
    """
    motions = []
    for intent in (*view.own, *view.others):
        if intent.path is not None:
            continue
        label = view.label(intent)
        for volume in intent.airspace:
            band = (volume.lower_m, volume.upper_m)
            for disc, window in _open_discs((volume,), epoch_s, window_s, settings):
                times, points = zip(*_disc_samples(disc, window, bounds), strict=True)
                path = TimedPath(np.array(points, dtype=float), np.array(times, dtype=float))
                motions.append(Motion(label, disc.radius_m, 0.0, path, band))
    return motions


def in_band(intent: StoredIntent, band_m: tuple[float, float]) -> bool:
    """Whether a volume of the intent's airspace overlaps the height band (open intervals)."""
    lower, upper = band_m
    return any(v.lower_m < upper and lower < v.upper_m for v in intent.airspace)


class IntentObstacles:
    """A view's intents as moving obstacles, for every departure a mission tries.

    A mission's clearing plans departing at one time after another (a suggestion tries its
    levels and later departures), and each plan needs the intents on its own clock. Each path
    is made a motion once, on the clock of ``epoch_s`` (UNIX), and its track the first time a
    departure's window takes it; another departure gets those tracks shifted in time
    (:meth:`at`). Only the intents with a volume in ``band_m`` when given.
    """

    def __init__(
        self,
        view: TenantView,
        bounds: Bounds,
        epoch_s: float,
        safety_distance_m: float,
        settings: VolumeSettings,
        band_m: tuple[float, float] | None = None,
    ) -> None:
        self._bounds, self._epoch_s = bounds, epoch_s
        self._safety_distance_m, self._settings = safety_distance_m, settings
        self._pad_s = padding_of(settings) + settings.time_uncertainty_s  # its and the flight's
        self._intents = [
            intent
            for intent in (*view.own, *view.others)
            if band_m is None or in_band(intent, band_m)
        ]
        self._labels = [view.label(intent) for intent in self._intents]
        self._motions = [
            intent.motion(epoch_s, label)
            for intent, label in zip(self._intents, self._labels, strict=True)
        ]
        self._tracks: dict[int, Track] = {}
        self._lock = threading.Lock()

    def _track(self, index: int, motion: Motion) -> Track:
        """The path's track on the epoch's clock, made on first use."""
        with self._lock:
            track = self._tracks.get(index)
            if track is None:
                track = path_track(motion, self._safety_distance_m, self._pad_s, self._bounds)
                self._tracks[index] = track
            return track

    def at(
        self,
        departure_at: float,
        horizon_s: float,
        as_volumes: Mapping[str, frozenset[int]] | None = None,
    ) -> tuple[Track, ...]:
        """Every intent between ``departure_at`` (UNIX) and ``horizon_s`` later, on its clock.

        Paths as their tracks (on the map only while their volumes may meet the flight's:
        :func:`path_track`), with the discs of the volumes ``as_volumes`` names for the intent
        (indices into its airspace); intents without a path as the discs of all their volumes.
        """
        shift, chosen = self._epoch_s - departure_at, as_volumes or {}
        window, pad = (0.0, horizon_s), self._pad_s
        tracks: list[Track] = []
        for index, (intent, motion) in enumerate(zip(self._intents, self._motions, strict=True)):
            volumes = intent.airspace
            if motion is not None:
                volumes = tuple(volumes[i] for i in sorted(chosen.get(intent.intent_id, ())))
                if motion.end_s + shift + pad >= 0.0 and motion.start_s + shift - pad <= horizon_s:
                    track = self._track(index, motion)
                    tracks.append(track.shifted(shift) if shift else track)
            label = self._labels[index]
            tracks += volume_tracks(
                label, volumes, departure_at, window, self._bounds, self._settings
            )
        return tuple(tracks)
