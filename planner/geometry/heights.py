"""Heights of GeoJSON features: OpenStreetMap's building tags and a zone's floor and ceiling.

A building's top is its ``height`` (metres), else its ``building:levels`` times the level height;
its underside is its ``min_height``, else its ``building:min_level`` times the level height, else
the ground. A top of 0 (OpenStreetMap's ``building:levels=0``: a roof or a part underground) says
nothing of its height: the map's default applies, as where no tag is given. A no-fly or soft zone
(``kind: no_fly``, ``kind: soft``) holds from ``floor_m`` to ``ceiling_m`` (0 and without end by
default). A value is a number, or a string holding one (``"12"``, ``"12.5 m"``); anything else is
refused, naming the feature and the tag.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from planner.core.errors import InvalidMapError
from planner.core.types import ObstacleKind

__all__ = ["HeightRule", "feature_heights"]

_METRES = re.compile(r"\s*(\d+(?:\.\d*)?|\.\d+)\s*(?:m)?\s*")


@dataclass(frozen=True)
class HeightRule:
    """How tags become heights: metres per level, and the top of a building with no tag.

    >>> HeightRule().level_height_m, HeightRule().default_height_m
    (3.0, inf)
    """

    level_height_m: float = 3.0
    default_height_m: float = math.inf


def _number(properties: Mapping[str, Any], tag: str, obstacle_id: str) -> float | None:
    """The tag's value in metres (or levels), None when absent; refused when not a number."""
    value = properties.get(tag)
    if value is None:
        return None
    if isinstance(value, int | float) and not isinstance(value, bool):
        number = float(value)
    elif isinstance(value, str) and _METRES.fullmatch(value):
        number = float(_METRES.fullmatch(value).group(1))  # type: ignore[union-attr]
    else:
        number = math.nan
    if not math.isfinite(number) or number < 0:
        raise InvalidMapError(
            f"obstacle {obstacle_id!r}: its {tag!r} ({value!r}) is not a number of metres "
            "(or levels) >= 0",
            obstacle_id=obstacle_id,
        )
    return number


def _building(properties: Mapping[str, Any], rule: HeightRule, name: str) -> tuple[float, float]:
    level = rule.level_height_m
    height, levels = (
        _number(properties, "height", name),
        _number(properties, "building:levels", name),
    )
    top = height if height else (levels * level if levels else rule.default_height_m)
    base = _number(properties, "min_height", name)
    if base is None:
        min_level = _number(properties, "building:min_level", name)
        base = min_level * level if min_level is not None else 0.0
    return base, top


def feature_heights(
    properties: Mapping[str, Any], kind: ObstacleKind, rule: HeightRule, obstacle_id: str
) -> tuple[float, float]:
    """``(base_m, top_m)`` of one feature: its underside (or floor) and its top (or ceiling).

    >>> feature_heights({"building:levels": "4"}, ObstacleKind.BUILDING, HeightRule(), "b")
    (0.0, 12.0)
    >>> feature_heights({"height": "7.5 m", "building:min_level": 1}, ObstacleKind.BUILDING,
    ...                 HeightRule(), "b")
    (3.0, 7.5)
    >>> feature_heights({"floor_m": 60}, ObstacleKind.NO_FLY, HeightRule(), "zone")
    (60.0, inf)
    >>> feature_heights({"height": "tall"}, ObstacleKind.BUILDING, HeightRule(), "b")
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: obstacle 'b': its 'height' ('tall') is not a number ...
    """
    if kind is not ObstacleKind.BUILDING:
        floor = _number(properties, "floor_m", obstacle_id)
        ceiling = _number(properties, "ceiling_m", obstacle_id)
        return (floor or 0.0, math.inf if ceiling is None else ceiling)
    return _building(properties, rule, obstacle_id)
