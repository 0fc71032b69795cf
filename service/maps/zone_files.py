"""A map's zone files (ED-318, ED-269): their zones as no-fly or soft zones, and what was left out.

Every file is read zone by zone (:mod:`service.maps.zone_formats`); a file that is not one of
its format at all (no list of features) is refused, naming it, and within a file each zone that
is not read is named with its reason (:class:`~service.maps.zone_parts.Ignored`), never dropped
unsaid. The counts of a map's zone files (zones, and positions: a circle as its 64 sides) are
checked with the map's before anything is read.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from planner import InvalidMapError, LocalFrame, Obstacle
from service.maps.zone_formats import read_ed269, read_ed318
from service.maps.zone_parts import FileZone, Ignored, ZoneReading, ZoneWeights
from service.schemas import ZoneFileIn

__all__ = ["ZoneFiles", "read_zone_files", "zone_file_counts"]

_CIRCLE_SIDES = 64
_CITY_SOFT = "a soft zone, and a city map does not plan soft zones yet, so it is flown through"
_DEFAULT_WEIGHTS = ZoneWeights()


@dataclass(frozen=True)
class ZoneFiles:
    """The zones of a map's zone files (no-fly and soft), and their elements left out."""

    zones: tuple[FileZone, ...] = ()
    ignored: tuple[Ignored, ...] = ()

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The zones as the planner plans round them."""
        return tuple(zone.zone for zone in self.zones)

    def without_soft(self) -> ZoneFiles:
        """Its soft zones left out, each named (a city map does not plan soft zones yet)."""
        soft = [zone for zone in self.zones if zone.zone.is_soft]
        left_out = tuple(
            Ignored(zone.file, zone.zone.id, f"{zone.restriction}: {_CITY_SOFT}") for zone in soft
        )
        kept = tuple(zone for zone in self.zones if not zone.zone.is_soft)
        return ZoneFiles(kept, self.ignored + left_out)


def _features(file: ZoneFileIn, index: int) -> list[Any]:
    document = file.document
    features = document.get("features")
    is_collection = file.format == "ed269" or document.get("type") == "FeatureCollection"
    if not is_collection or not isinstance(features, list):
        shape = "a FeatureCollection of UAS zones" if file.format == "ed318" else "{features: []}"
        raise InvalidMapError(
            f"zone_files[{index}] is not an {file.format.upper()} document ({shape})",
            obstacle_id=f"zone_files[{index}]",
        )
    return features


def read_zone_files(
    files: Sequence[ZoneFileIn],
    frame: LocalFrame | None,
    ground_amsl_m: float | None,
    weights: ZoneWeights = _DEFAULT_WEIGHTS,
) -> ZoneFiles:
    """The zones of ``files`` in ``frame``'s metres; a map without a frame is refused.

    ``weights`` are the soft zones' weights of ``CONDITIONAL`` and ``NO_RESTRICTION``.
    """
    if not files:
        return ZoneFiles()
    if frame is None:
        raise InvalidMapError(
            "zone_files need the map's georeference: give the local map its origin",
            obstacle_id="zone_files",
        )
    zones: list[FileZone] = []
    ignored: list[Ignored] = []
    for index, file in enumerate(files):
        reader = read_ed318 if file.format == "ed318" else read_ed269
        read, left_out = reader(
            _features(file, index), ZoneReading(index, frame, ground_amsl_m, weights)
        )
        zones += read
        ignored += left_out
    return ZoneFiles(tuple(zones), tuple(ignored))


def _positions(value: Any) -> int:
    """Positions (lists of 2 or 3 numbers) anywhere in ``value``, a circle as its sides."""
    count, stack = 0, [value]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            count += _CIRCLE_SIDES if "radius" in item else 0
            stack.extend(item.values())
        elif isinstance(item, list):
            if 2 <= len(item) <= 3 and all(isinstance(v, int | float) for v in item):
                count += 1
            else:
                stack.extend(item)
    return count


def zone_file_counts(files: Sequence[ZoneFileIn] | None) -> tuple[int, int]:
    """``(zones, positions)`` of a map's zone files, counted before they are read."""
    if not files:
        return 0, 0
    features = [f.document.get("features") for f in files]
    zones = sum(len(listed) for listed in features if isinstance(listed, list))
    return zones, sum(_positions(f.document) for f in files)
