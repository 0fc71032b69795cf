"""``skyroute intents list|show|create|update|delete|query MAP ...``: a map's airspace intents.

MAP is a registered map id or a map file (registered first, as ``batch`` does). A flight comes
from a file: ``--plan`` (a plan's JSON answer, as ``skyroute plan -o`` writes it: its
waypoints), ``--waypoints`` (a JSON list of ``{"x", "y", "t"}``, ``z`` optional) or
``--extents`` (a JSON list of ASTM F3548 Volume4D, or one); ``query --area`` takes one
Volume4D. Each prints a short table or block, or the client's typed answer as JSON with
``--json``. A change and a deletion need the intent's current ``--ovn`` (``show`` prints it);
``create --take-suggestion`` posts the refusal's suggestion when the intent is refused, and
``update --take-suggestion`` makes the suggested change when the change is refused.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from clients.cli.connect import add_connection_arguments, connect
from clients.cli.inputs import EXIT_OK, CliError, MapInput, load_json, load_map
from clients.cli.intent_text import block, listing, to_json_text
from clients.errors import IntentConflictError
from clients.intent_results import Airspace, Intent
from clients.results import Plan
from clients.utm import State

if TYPE_CHECKING:
    from clients.sync import SkyrouteClient

__all__ = ["add_parser", "flight_options"]

_STATES = tuple(state.value for state in State)


_OVN_HELP = "the intent's current ovn (write --ovn=VALUE if it begins with -)"


def _common(parser: argparse.ArgumentParser, *, intent: bool = False) -> None:
    parser.add_argument("map", metavar="MAP", help="map id, or a map file to register first")
    if intent:
        parser.add_argument("intent_id", metavar="INTENT_ID")
    parser.add_argument("--json", action="store_true", help="print the answer as JSON")
    add_connection_arguments(parser)


def _flight_arguments(parser: argparse.ArgumentParser) -> None:
    flight = parser.add_mutually_exclusive_group()
    flight.add_argument("--plan", type=Path, metavar="FILE", help="a plan's JSON answer")
    flight.add_argument("--waypoints", type=Path, metavar="FILE", help='[{"x","y","t"}, ...]')
    flight.add_argument("--extents", type=Path, metavar="FILE", help="F3548 Volume4D list")
    parser.add_argument("--departure-at", type=float, metavar="UNIX_S", help="default now")
    parser.add_argument("--priority", type=int, help="F3548 priority (default 0)")
    parser.add_argument("--radius-m", type=float, help="the UAV's radius (the service's default)")
    parser.add_argument("--safety-distance-m", type=float, help="the UAV's safety distance")


def add_parser(commands: Any) -> None:
    """Register ``intents`` and its six subcommands on the ``skyroute`` parser."""
    top = commands.add_parser(
        "intents",
        help="list, show, create, change, delete or query airspace intents",
        description=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    actions = top.add_subparsers(title="actions", metavar="ACTION", required=True)
    listed = actions.add_parser("list", help="this key's active intents on the map")
    _common(listed)
    listed.set_defaults(command=_list)
    shown = actions.add_parser("show", help="one intent whole (with its ovn)")
    _common(shown, intent=True)
    shown.set_defaults(command=_show)
    created = actions.add_parser("create", help="reserve a flight (--plan/--waypoints/--extents)")
    _common(created)
    _flight_arguments(created)
    created.add_argument("--state", choices=("Accepted", "Activated"), help="default Accepted")
    created.add_argument(
        "--take-suggestion", action="store_true", help="if refused, post the suggestion instead"
    )
    created.set_defaults(command=_create)
    changed = actions.add_parser("update", help="change an intent (new flight and/or state)")
    _common(changed, intent=True)
    changed.add_argument("--ovn", required=True, help=_OVN_HELP)
    _flight_arguments(changed)
    changed.add_argument("--state", choices=_STATES, help="the new state")
    changed.add_argument(
        "--take-suggestion", action="store_true", help="if refused, make the suggested change"
    )
    changed.set_defaults(command=_update)
    deleted = actions.add_parser("delete", help="release an intent")
    _common(deleted, intent=True)
    deleted.add_argument("--ovn", required=True, help=_OVN_HELP)
    deleted.set_defaults(command=_delete)
    queried = actions.add_parser("query", help="the intents that meet a 4D volume")
    _common(queried)
    queried.add_argument("--area", type=Path, required=True, metavar="FILE", help="a Volume4D")
    queried.set_defaults(command=_query)


def _list_of_objects(path: Path, what: str) -> list[dict[str, Any]]:
    content = load_json(path)
    content = [content] if isinstance(content, dict) else content
    if (
        not isinstance(content, list)
        or not content
        or not all(isinstance(i, dict) for i in content)
    ):
        raise CliError(f"{path}: give {what} (a JSON list of objects)")
    return content


def flight_options(args: argparse.Namespace) -> dict[str, Any]:
    """The client's keyword arguments for the flight and options the command line gives."""
    options: dict[str, Any] = {}
    if args.plan is not None:
        content = load_json(args.plan)
        if not isinstance(content, dict) or not isinstance(content.get("waypoints"), list):
            raise CliError(f"{args.plan}: not a plan's JSON answer (no waypoints)")
        options["waypoints"] = Plan.from_json(content)
    elif args.waypoints is not None:
        options["waypoints"] = _list_of_objects(args.waypoints, "waypoints")
    elif args.extents is not None:
        options["extents"] = _list_of_objects(args.extents, "F3548 Volume4D extents")
    uav = {"radius_m": args.radius_m, "safety_distance_m": args.safety_distance_m}
    if any(value is not None for value in uav.values()):
        options["uav"] = {name: value for name, value in uav.items() if value is not None}
    for name in ("departure_at", "priority", "state"):
        if getattr(args, name, None) is not None:
            options[name] = getattr(args, name)
    return options


def _map_id(client: SkyrouteClient, source: MapInput) -> str:
    if source.document is not None:
        return client.register_map(source.document).map_id
    assert source.map_id is not None
    return source.map_id


def _print_intent(args: argparse.Namespace, intent: Intent) -> int:
    print(to_json_text(intent) if args.json else block(intent))
    return EXIT_OK


def _print_airspace(args: argparse.Namespace, airspace: Airspace) -> int:
    print(to_json_text(airspace) if args.json else listing(airspace.intents, len(airspace.others)))
    return EXIT_OK


def _run(args: argparse.Namespace, work: Any) -> int:
    args.source = source = load_map(args.map)
    with connect(args, demo_map=source.map_id == "demo") as client:
        return int(work(client, _map_id(client, source)))


def _list(args: argparse.Namespace) -> int:
    return _run(args, lambda client, map_id: _print_airspace(args, client.airspace(map_id)))


def _show(args: argparse.Namespace) -> int:
    return _run(
        args, lambda client, map_id: _print_intent(args, client.get_intent(map_id, args.intent_id))
    )


def _or_suggestion(
    args: argparse.Namespace, client: SkyrouteClient, map_id: str, send: Callable[[], Intent]
) -> Intent:
    """``send()``, or with ``--take-suggestion`` the refusal's suggestion sent instead."""
    try:
        return send()
    except IntentConflictError as refused:
        problem = refused.problem
        if not args.take_suggestion or (problem.suggestion is None and not problem.suggestion_url):
            raise
        try:
            suggestion = client.wait_suggestion(refused)  # handed out later: read it first
        except (ValueError, TimeoutError) as none:
            raise CliError(f"refused ({problem.detail}); {none}", 1) from none
        how = "posting" if suggestion.intent_id is None else "making the change of"
        print(
            f"skyroute: refused ({refused.problem.detail}); {how} the suggestion, "
            f"arriving {suggestion.later_s:+.1f} s",
            file=sys.stderr,
        )
        return client.post_suggestion(map_id, suggestion)


def _create(args: argparse.Namespace) -> int:
    options = flight_options(args)
    if "waypoints" not in options and "extents" not in options:
        raise CliError("give the flight: --plan, --waypoints or --extents", 2)

    def work(client: SkyrouteClient, map_id: str) -> int:
        made = _or_suggestion(args, client, map_id, lambda: client.create_intent(map_id, **options))
        return _print_intent(args, made)

    return _run(args, work)


def _update(args: argparse.Namespace) -> int:
    options = flight_options(args)

    def work(client: SkyrouteClient, map_id: str) -> int:
        def change() -> Intent:
            return client.update_intent(map_id, args.intent_id, args.ovn, **options)

        return _print_intent(args, _or_suggestion(args, client, map_id, change))

    return _run(args, work)


def _delete(args: argparse.Namespace) -> int:
    def work(client: SkyrouteClient, map_id: str) -> int:
        client.delete_intent(map_id, args.intent_id, args.ovn)
        print(f"deleted {args.intent_id}")
        return EXIT_OK

    return _run(args, work)


def _query(args: argparse.Namespace) -> int:
    (area,) = _list_of_objects(args.area, "one F3548 Volume4D")[:1]
    return _run(
        args, lambda client, map_id: _print_airspace(args, client.query_intents(map_id, area))
    )
