"""``skyroute batch MAP PAIRS.json``: many start/goal pairs on one map, with a progress bar."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from clients.cli.connect import add_connection_arguments, connect
from clients.cli.inputs import EXIT_OK, CliError, check_output_folders, load_json, load_map
from clients.cli.plan import ALGORITHMS
from clients.cli.progress import ProgressBar
from clients.results import BatchItem

__all__ = ["add_parser", "load_pairs", "run"]


def add_parser(commands: Any) -> None:
    """Register ``batch`` on the subcommands of the ``skyroute`` parser."""
    parser = commands.add_parser(
        "batch",
        help="plan many start/goal pairs on one map",
        description='Plan every pair of PAIRS (a JSON list of {"start": [x, y], "goal": '
        '[x, y], "id": ...}) on MAP, CHUNK pairs per request, with a progress bar.',
    )
    parser.add_argument("map", metavar="MAP", help="map file (.geojson/.json) or map id")
    parser.add_argument("pairs", metavar="PAIRS", type=Path, help="JSON file of the pairs")
    parser.add_argument("--algorithm", choices=ALGORITHMS, default="astar_apf")
    parser.add_argument("--chunk", type=int, default=10, help="pairs per request (10)")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE", help="write results as JSON")
    parser.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="show the progress bar (default: when stderr is a terminal)",
    )
    add_connection_arguments(parser)
    parser.set_defaults(command=run)


def load_pairs(path: Path) -> list[dict[str, Any]]:
    """The pairs of a PAIRS file, each checked to have a start and a goal of two numbers."""
    content = load_json(path)
    if not isinstance(content, list) or not content:
        raise CliError(f"{path}: give a non-empty JSON list of pairs")
    for index, pair in enumerate(content):
        ok = isinstance(pair, dict) and all(
            isinstance(pair.get(key), list) and len(pair[key]) == 2 for key in ("start", "goal")
        )
        if not ok:
            raise CliError(f'{path}: pair [{index}] needs "start": [x, y] and "goal": [x, y]')
    return content


def _line(item: BatchItem) -> str:
    name = item.id if item.id is not None else f"#{item.index}"
    if item.error is not None:
        return f"{name:<16} {item.error.code:<22} {item.error.detail}"
    assert item.metrics is not None
    clearance = item.metrics.min_clearance_m
    shown = "-" if clearance is None else f"{clearance:.2f} m"
    return f"{name:<16} {item.status or '':<22} {item.metrics.length_m:9.1f} m  clearance {shown}"


def run(args: argparse.Namespace) -> int:
    """Plan the pairs chunk by chunk; print one line per pair; 0 unless the service failed."""
    if args.chunk < 1:
        raise CliError("--chunk must be at least 1", 2)
    args.source = source = load_map(args.map)
    pairs = load_pairs(args.pairs)
    check_output_folders(args.output)
    items: list[BatchItem] = []
    bar = ProgressBar(len(pairs), "pairs", enabled=args.progress)
    with connect(args, demo_map=source.map_id == "demo") as client:
        reference = source.reference
        if source.document is not None:  # register once, then refer to it by id
            reference = {"map_id": client.register_map(source.document).map_id}
        for first in range(0, len(pairs), args.chunk):
            chunk = pairs[first : first + args.chunk]
            result = client.batch(chunk, algorithm=args.algorithm, **reference)
            items.extend(
                BatchItem(**{**item.__dict__, "index": item.index + first})
                for item in result.results
            )
            bar.advance(len(chunk))
    bar.close()
    for item in items:
        print(_line(item))
    failed = sum(item.error is not None for item in items)
    print(f"{len(items) - failed} planned, {failed} failed")
    if args.output:
        rows = [
            {
                "index": item.index,
                "id": item.id,
                "status": item.status,
                "reached": item.reached,
                "waypoints": [w.to_json() for w in item.waypoints],
                "metrics": item.metrics.to_json() if item.metrics else None,
                "error": dict(item.error.raw) if item.error else None,
            }
            for item in items
        ]
        args.output.write_text(json.dumps(rows, indent=2) + "\n")
    return EXIT_OK
