"""The ``skyroute`` command: one console script: serve, plan, batch, replay, intents, demo.

Exit codes (the same for every subcommand)::

    0  done (for plan: the path reaches the goal)
    1  a plan came back that does not reach the goal
    2  bad arguments
    3  a file is missing, unreadable, not JSON, or not a valid map
    4  the service rejected the problem (start inside a building, unreachable goal, ...)
    5  the service could not be reached or did not answer in time
    6  a part the command needs is not installed (the planner; Pillow for --png)
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from clients.cli import batch, intents, plan, replay
from clients.cli.inputs import (
    EXIT_INPUT,
    EXIT_PROBLEM,
    EXIT_SERVICE,
    EXIT_USAGE,
    CliError,
    MapInput,
)
from clients.cli.installed import require_planner
from clients.errors import ProblemError, SkyrouteError, TransportError

__all__ = ["main", "parser"]


def _serve(args: argparse.Namespace) -> int:
    require_planner("skyroute serve")
    from service.app.serve import main as serve_main

    return serve_main(args.serve_args)


def _demo(args: argparse.Namespace) -> int:
    require_planner("skyroute demo")
    from clients.cli import demo

    return demo.main(args.demo_args)


def parser() -> argparse.ArgumentParser:
    """The ``skyroute`` argument parser."""
    top = argparse.ArgumentParser(
        prog="skyroute",
        description="Plan safe, short, timed UAV paths over city maps.",
        epilog=__doc__.split("\n", 2)[2].replace("::", ":"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = top.add_subparsers(title="commands", metavar="COMMAND", required=True)
    serve = commands.add_parser(
        "serve", help="run the HTTP service (options: --host, --port, --workers)", add_help=False
    )
    serve.set_defaults(command=_serve)
    plan.add_parser(commands)
    batch.add_parser(commands)
    replay.add_parser(commands)
    intents.add_parser(commands)
    show = commands.add_parser(
        "demo", help="plan the built-in demo district with each algorithm", add_help=False
    )
    show.set_defaults(command=_demo)
    return top


def _about_the_map_file(error: ProblemError, source: MapInput | None) -> bool:
    """Whether the service found the map file itself malformed (not the problem on it)."""
    in_file = source is not None and source.path is not None
    return (
        in_file
        and (error.problem.field or "").startswith("map")
        and error.code
        in (
            "validation_error",
            "non_finite_number",
            "invalid_map",
        )
    )


def _problem_message(error: ProblemError, source: MapInput | None) -> str:
    problem = error.problem
    field = problem.field or ""
    if source is not None and source.path is not None and field.startswith("map"):
        where = field.removeprefix("map").lstrip(".") or "the map"
        first = problem.errors[0].message if problem.errors else problem.detail
        return f"{source.path}: {where}: {first} ({problem.code})"
    return f"{problem.detail} ({problem.code})"


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; errors are one line on stderr and an exit code (see above)."""
    arguments = list(sys.argv[1:] if argv is None else argv)
    top = parser()
    if arguments and arguments[0] in ("serve", "demo"):  # their own parsers take the rest
        args = argparse.Namespace(command=top.parse_args(arguments[:1]).command)
        args.serve_args = args.demo_args = arguments[1:]
    else:
        args = top.parse_args(arguments)
    try:
        return int(args.command(args))
    except CliError as error:
        print(f"skyroute: {error}", file=sys.stderr)
        return error.exit_code
    except ProblemError as error:
        source = getattr(args, "source", None)
        print(f"skyroute: {_problem_message(error, source)}", file=sys.stderr)
        return EXIT_INPUT if _about_the_map_file(error, source) else EXIT_PROBLEM
    except TransportError as error:
        print(f"skyroute: {getattr(args, 'url', None) or 'service'}: {error}", file=sys.stderr)
        return EXIT_SERVICE
    except SkyrouteError as error:
        print(f"skyroute: {error}", file=sys.stderr)
        return EXIT_SERVICE
    except KeyboardInterrupt:
        print("skyroute: interrupted", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    raise SystemExit(main())
