"""The figures of plans as a plain text table (one row per algorithm), for the terminal.

>>> from clients.results import Metrics
>>> print(table([("astar", "reached", Metrics(length_m=569.76, min_clearance_m=1.92,
...     mean_clearance_m=13.9, waypoint_count=34, flight_time_s=142.4, planning_ms=1.4))]))
algorithm  status    length_m  min_clear_m  mean_clear_m  waypoints  flight_s  plan_ms
astar      reached     569.76         1.92         13.90         34    142.40     1.40
"""

from __future__ import annotations

from collections.abc import Sequence

from clients.results import Metrics

__all__ = ["table"]

_COLUMNS = (
    ("length_m", "length_m", 10),
    ("min_clearance_m", "min_clear_m", 13),
    ("mean_clearance_m", "mean_clear_m", 14),
    ("waypoint_count", "waypoints", 11),
    ("flight_time_s", "flight_s", 10),
    ("planning_ms", "plan_ms", 9),
)


def _cell(value: float | int | None, width: int) -> str:
    """Counts as integers, measures with two decimals, a dash for none."""
    if value is None:
        return f"{'-':>{width}}"
    return f"{value:>{width}d}" if isinstance(value, int) else f"{value:>{width}.2f}"


def table(rows: Sequence[tuple[str, str, Metrics | None]]) -> str:
    """Rows of (algorithm, status, metrics) under one header line."""
    header = f"{'algorithm':<12} {'status':<14}" + "".join(
        f"{title:>{width}}" for _, title, width in _COLUMNS
    )
    lines = [header.rstrip()]
    for algorithm, status, metrics in rows:
        cells = "".join(
            _cell(None if metrics is None else getattr(metrics, name), width)
            for name, _, width in _COLUMNS
        )
        lines.append(f"{algorithm:<12} {status:<14}{cells}".rstrip())
    return "\n".join(lines)
