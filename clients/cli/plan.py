"""``skyroute plan MAP --start X,Y --goal X,Y``: one plan, its figures, a file, a picture."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from clients.cli.connect import add_connection_arguments, connect
from clients.cli.inputs import (
    EXIT_NOT_INSTALLED,
    EXIT_NOT_REACHED,
    EXIT_OK,
    CliError,
    MapInput,
    check_output_folders,
    load_map,
    parse_point,
)
from clients.cli.table import table
from clients.errors import ProblemError
from clients.results import Metrics, Plan

if TYPE_CHECKING:
    from clients.sync import SkyrouteClient

__all__ = ["add_parser", "run"]

ALGORITHMS = ("astar_apf", "astar_smooth", "astar", "apf")
FORMATS = ("json", "geojson", "qgc_plan", "wpl")


def point_argument(text: str) -> tuple[float, float]:
    """An argparse ``type``: ``X,Y`` (negative values as ``--start=-0.12,51.5``)."""
    try:
        return parse_point(text)
    except CliError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _algorithms(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in ALGORITHMS]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown algorithm {unknown[0]!r}; choose from {', '.join(ALGORITHMS)}"
        )
    return names


def add_parser(commands: Any) -> None:
    """Register ``plan`` on the subcommands of the ``skyroute`` parser."""
    parser = commands.add_parser(
        "plan",
        help="plan one path on a map file or a registered map",
        description="Plan from --start to --goal on MAP: a GeoJSON FeatureCollection (lon/lat) "
        "or a local map file (metres), or the id of a registered map ('demo' is built in). "
        "Points are X,Y in the map's frame: metres for local maps, lon,lat for GeoJSON "
        "(write a negative value as --start=-0.12,51.5).",
    )
    parser.add_argument("map", metavar="MAP", help="map file (.geojson/.json) or map id")
    parser.add_argument("--start", required=True, type=point_argument, metavar="X,Y")
    parser.add_argument("--goal", required=True, type=point_argument, metavar="X,Y")
    parser.add_argument("--algorithm", choices=ALGORITHMS, default="astar_apf")
    parser.add_argument(
        "--compare",
        type=_algorithms,
        default=[],
        metavar="ALG[,ALG]",
        help="baselines to plan beside it, e.g. astar,apf",
    )
    parser.add_argument("--format", choices=FORMATS, default=None, help="output format (json)")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE", help="write the plan here")
    parser.add_argument("--svg", type=Path, metavar="FILE", help="draw the plan as SVG")
    parser.add_argument("--png", type=Path, metavar="FILE", help="draw the plan as PNG")
    add_connection_arguments(parser)
    parser.set_defaults(command=run)


def _map_document(client: SkyrouteClient, source: MapInput) -> Mapping[str, Any]:
    if source.document is not None:
        return source.document
    assert source.map_id is not None
    return client.get_map(source.map_id).map


def _baseline_plans(
    client: SkyrouteClient, args: argparse.Namespace, source: MapInput
) -> dict[str, Plan]:
    """Each compared baseline's own plan (its path), for the picture; failures are left out."""
    plans = {}
    for name in args.compare:
        try:
            plans[name] = client.plan(args.start, args.goal, algorithm=name, **source.reference)
        except ProblemError:
            continue
    return plans


def _draw(
    client: SkyrouteClient, args: argparse.Namespace, source: MapInput, plan: Plan
) -> str | None:
    """Write the pictures asked for; what is missing when the PNG needs Pillow, else None."""
    from clients.picture import plan_scene, render_svg, shapes_from_document

    shapes = shapes_from_document(_map_document(client, source))
    title = f"{Path(source.label).name}: {plan.algorithm} from {args.start} to {args.goal}"
    scene = plan_scene(shapes, plan, _baseline_plans(client, args, source), title=title)
    if args.svg:
        _write(args.svg, render_svg(scene, title).encode())
    if args.png:
        from clients.picture.png import write_png

        try:
            write_png(scene, args.png)
        except ImportError as missing:  # Pillow: the only import write_png makes
            return str(missing)
        except OSError as error:
            raise CliError(f"{args.png}: cannot write it ({error.strerror})") from None
    return None


def _write(path: Path, content: bytes) -> None:
    try:
        path.write_bytes(content)
    except OSError as error:
        raise CliError(f"{path}: cannot write it ({error.strerror})") from None


def _rows(plan: Plan) -> list[tuple[str, str, Metrics | None]]:
    rows: list[tuple[str, str, Metrics | None]] = [(plan.algorithm, plan.status, plan.metrics)]
    for name, baseline in plan.baselines.items():
        status = baseline.status or (baseline.error.code if baseline.error else "failed")
        rows.append((name, status, baseline.metrics))
    return rows


def _report(args: argparse.Namespace, plan: Plan, document: bytes, drawn: list[Path]) -> None:
    """Write the document, print the figures and what was drawn (stderr when stdout is data)."""
    figures = table(_rows(plan))
    to_stdout = bool(args.format) and not args.output
    if args.output:
        _write(args.output, document)
        print(figures)
        print(f"wrote {args.output} ({args.format or 'json'})")
    elif to_stdout:
        sys.stdout.buffer.write(document)
        print(figures, file=sys.stderr)
    else:
        print(figures)
    for picture in drawn:
        print(f"drew {picture}", file=sys.stderr if to_stdout else None)


def run(args: argparse.Namespace) -> int:
    """Plan, print the figures, write the file and the pictures; 0 if the goal is reached.

    Without Pillow, ``--png`` is exit code 6 after everything else is written (the SVG too).
    """
    args.source = source = load_map(args.map)
    check_output_folders(args.output, args.svg, args.png)
    options = {"algorithm": args.algorithm, **source.reference}
    format = args.format or "json"
    png_missing = None
    with connect(args, demo_map=source.map_id == "demo") as client:
        plan = client.plan(args.start, args.goal, compare=args.compare, **options)
        if format == "json":
            document = (json.dumps(plan.to_json(), indent=2) + "\n").encode()
        else:
            document = client.export(format, args.start, args.goal, **options).content
        if args.svg or args.png:
            png_missing = _draw(client, args, source, plan)
    drawn = [picture for picture in (args.svg, None if png_missing else args.png) if picture]
    _report(args, plan, document, drawn)
    if png_missing:
        raise CliError(f"{args.png}: not drawn: {png_missing}", EXIT_NOT_INSTALLED)
    return EXIT_OK if plan.reached else EXIT_NOT_REACHED
