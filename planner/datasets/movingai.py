"""Parsers for the Moving AI Lab grid benchmark formats (``.map`` and ``.map.scen`` text)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.core.errors import InvalidMapError

__all__ = ["Scenario", "parse_map", "parse_scenarios"]

_PASSABLE = frozenset(".GS")


@dataclass(frozen=True)
class Scenario:
    """One query: start and goal as grid cells ``(row, col)`` and the optimal octile length."""

    bucket: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def parse_map(text: str) -> np.ndarray:
    r"""The free-cell mask (rows x cols) of an octile ``.map`` text; accepts CRLF and LF.

    Row 0 is the file's first grid line (the format's y = 0).

    >>> parse_map("type octile\nheight 2\nwidth 3\nmap\n.@.\n..T\n").astype(int)
    array([[1, 0, 1],
           [1, 1, 0]])
    """
    lines = text.splitlines()
    header = dict(line.split(maxsplit=1) for line in lines[:3] if " " in line)
    try:
        height, width = int(header["height"]), int(header["width"])
        start = lines.index("map") + 1
    except (KeyError, ValueError) as error:
        raise InvalidMapError("not a Moving AI map: missing height, width or 'map' line") from error
    rows = lines[start : start + height]
    if len(rows) != height or any(len(row) != width for row in rows):
        raise InvalidMapError(f"Moving AI map body is not {height} rows of {width} characters")
    chars = np.array([list(row) for row in rows])
    return np.isin(chars, list(_PASSABLE))


def parse_scenarios(text: str) -> list[Scenario]:
    r"""The scenarios of a ``.map.scen`` text (version 1, tab-separated, x = column, y = row).

    >>> parse_scenarios("version 1\n0\tm.map\t4\t4\t1\t2\t3\t0\t2.82842712\n")
    [Scenario(bucket=0, start=(2, 1), goal=(0, 3), optimal_length=2.82842712)]
    """
    scenarios = []
    for line in text.splitlines()[1:]:
        fields = line.split("\t")
        if len(fields) < 9:
            continue
        start_x, start_y, goal_x, goal_y = (int(v) for v in fields[4:8])
        scenarios.append(
            Scenario(int(fields[0]), (start_y, start_x), (goal_y, goal_x), float(fields[8]))
        )
    return scenarios
