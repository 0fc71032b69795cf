"""The figures of plans as a plain text table (one row per algorithm), for the terminal.

A plan that stops short of the goal (``apf`` in a local minimum) has no length or flight time
of a flight to the goal to compare: those cells are dashes, and a note under the table says how
far it went.

>>> from clients.results import Metrics
>>> print(table([("astar", "reached", Metrics(length_m=569.76, min_clearance_m=1.92,
...     mean_clearance_m=13.9, waypoint_count=34, flight_time_s=142.4, planning_ms=1.4)),
...     ("apf", "local_minimum", Metrics(length_m=403.25, min_clearance_m=5.4,
...     mean_clearance_m=14.1, waypoint_count=1614, flight_time_s=100.81, planning_ms=0.5))]))
algorithm    status          length_m  min_clear_m  mean_clear_m  waypoints  flight_s  plan_ms
astar        reached           569.76         1.92         13.90         34    142.40     1.40
apf          local_minimum          -         5.40         14.10       1614         -     0.50
apf stopped short of the goal (local_minimum) after 403.25 m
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
_TO_THE_GOAL = {"length_m", "flight_time_s"}  # figures of a flight to the goal
_REACHED = "reached"


def _cell(value: float | int | None, width: int) -> str:
    """Counts as integers, measures with two decimals, a dash for none."""
    if value is None:
        return f"{'-':>{width}}"
    return f"{value:>{width}d}" if isinstance(value, int) else f"{value:>{width}.2f}"


def _value(metrics: Metrics | None, name: str, reached: bool) -> float | int | None:
    if metrics is None or (name in _TO_THE_GOAL and not reached):
        return None
    return getattr(metrics, name)


def table(rows: Sequence[tuple[str, str, Metrics | None]]) -> str:
    """Rows of (algorithm, status, metrics) under one header line, and a note per short plan."""
    header = f"{'algorithm':<12} {'status':<14}" + "".join(
        f"{title:>{width}}" for _, title, width in _COLUMNS
    )
    lines, notes = [header.rstrip()], []
    for algorithm, status, metrics in rows:
        reached = status == _REACHED
        cells = "".join(_cell(_value(metrics, name, reached), width) for name, _, width in _COLUMNS)
        lines.append(f"{algorithm:<12} {status:<14}{cells}".rstrip())
        if metrics is not None and not reached:
            notes.append(
                f"{algorithm} stopped short of the goal ({status}) after {metrics.length_m:.2f} m"
            )
    return "\n".join(lines + notes)
