"""``skyroute replay SCENARIO.json``: fly a closed-loop replanning scenario, one line per event.

A scenario is the body of ``POST /v1/replan/stream``: ``map`` (inline, or the path of a map
file relative to the scenario) or ``map_id``, ``start``, ``goal``, ``moving_obstacles`` (the
true tracks), and optionally ``uav``, ``planner`` and ``simulation``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from clients.cli.connect import add_connection_arguments, connect
from clients.cli.inputs import EXIT_NOT_REACHED, EXIT_OK, CliError, load_json, load_map
from clients.cli.progress import ProgressBar
from clients.events import DoneEvent, PlanEvent, ProgressEvent, ReplanEvent, StreamEvent

__all__ = ["add_parser", "describe", "load_scenario", "run"]


def add_parser(commands: Any) -> None:
    """Register ``replay`` on the subcommands of the ``skyroute`` parser."""
    parser = commands.add_parser(
        "replay",
        help="fly a replanning scenario with moving obstacles and print each event",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("scenario", metavar="SCENARIO", type=Path, help="scenario JSON file")
    parser.add_argument("--realtime", action="store_true", help="pace events at flight time")
    parser.add_argument("--verbose", action="store_true", help="print progress events too")
    parser.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="show the progress bar (default: when stderr is a terminal)",
    )
    add_connection_arguments(parser)
    parser.set_defaults(command=run)


def load_scenario(path: Path) -> dict[str, Any]:
    """The scenario's request body; a ``map`` given as a file name is read from beside it."""
    scenario = load_json(path)
    if not isinstance(scenario, dict):
        raise CliError(f"{path}: a scenario is a JSON object")
    for key in ("start", "goal"):
        if not (isinstance(scenario.get(key), list) and len(scenario[key]) == 2):
            raise CliError(f"{path}: '{key}' must be [x, y]")
    if isinstance(scenario.get("map"), str):
        scenario["map"] = load_map(str(path.parent / scenario["map"])).document
    if ("map" in scenario) == ("map_id" in scenario):
        raise CliError(f"{path}: give 'map' (a map or a map file) or 'map_id'")
    return scenario


def _figure(value: float | None, unit: str) -> str:
    return "-" if value is None else f"{value:.1f} {unit}"


def describe(event: StreamEvent) -> str:
    """One line for an event.

    >>> from clients.events import ProgressEvent
    >>> describe(ProgressEvent("7", 40, 20.0, (88.0, 75.5)))
    '  20.0 s  progress  step 40 at (88.0, 75.5)'
    """
    if isinstance(event, PlanEvent):
        plan = event.plan
        return (
            f"{event.time_s:6.1f} s  plan      {plan.metrics.length_m:.1f} m, "
            f"{len(plan.waypoints)} waypoints, arrival at {plan.waypoints[-1].t_s:.1f} s"
        )
    if isinstance(event, ReplanEvent):
        reason = event.reason
        return (
            f"{event.time_s:6.1f} s  replan    {reason.obstacle_id}: predicted "
            f"{_figure(reason.predicted_distance_m, 'm')} at {_figure(reason.conflict_time_s, 's')}"
            f" -> {reason.method} ({reason.took_ms:.0f} ms), "
            f"{event.plan.metrics.length_m:.1f} m to go"
        )
    if isinstance(event, ProgressEvent):
        x, y = event.position
        return f"{event.time_s:6.1f} s  progress  step {event.step} at ({x:.1f}, {y:.1f})"
    if isinstance(event, DoneEvent):
        m = event.metrics
        closest = min(m.separations, key=lambda s: s.distance_m, default=None)
        near = f" ({closest.obstacle_id})" if closest else ""
        return (
            f"  done    {event.status}: flew {m.length_m:.1f} m, arrival "
            f"{_figure(m.arrival_s, 's')}, min separation {_figure(m.min_separation_m, 'm')}{near},"
            f" min clearance {_figure(m.min_clearance_m, 'm')}, {m.replans} replans, "
            f"{m.collisions} collisions" + (f" ({event.detail})" if event.detail else "")
        )
    return f"  {type(event).__name__}"


def run(args: argparse.Namespace) -> int:
    """Stream the flight, print its events; 0 if the UAV reached the goal."""
    scenario = load_scenario(args.scenario)
    if args.realtime:
        scenario.setdefault("simulation", {})["realtime"] = True
    start, goal = scenario.pop("start"), scenario.pop("goal")
    bar: ProgressBar | None = None
    status = "none"
    with connect(args, demo_map=scenario.get("map_id") == "demo") as client:
        for event in client.replan_stream(start, goal, **scenario):
            if isinstance(event, PlanEvent):
                total = round(event.plan.waypoints[-1].t_s)
                bar = ProgressBar(total, "s flown", enabled=args.progress)
            if isinstance(event, ProgressEvent) and not args.verbose:
                if bar is not None:
                    bar.advance(round(event.time_s) - bar.done)
                continue
            if bar is not None and bar.enabled:
                bar.stream.write("\r\x1b[K")
            print(describe(event), flush=True)
            if isinstance(event, DoneEvent):
                status = event.status
    if bar is not None:
        bar.close()
    return EXIT_OK if status == "reached" else EXIT_NOT_REACHED
