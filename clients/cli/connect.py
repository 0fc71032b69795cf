"""The client a command talks through: the service at ``--url``, or the app in this process."""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterator
from contextlib import contextmanager

from clients.cli.inputs import EXIT_USAGE, CliError
from clients.sync import SkyrouteClient

__all__ = ["add_connection_arguments", "connect"]


def add_connection_arguments(parser: argparse.ArgumentParser) -> None:
    """``--url`` and ``--api-key`` (default ``SKYROUTE_API_KEY``)."""
    parser.add_argument(
        "--url",
        help="plan on the skyroute service at this URL (default: in this process)",
    )
    parser.add_argument(
        "--api-key",
        default=os.environ.get("SKYROUTE_API_KEY"),
        help="API key for --url (default: $SKYROUTE_API_KEY)",
    )


@contextmanager
def connect(args: argparse.Namespace) -> Iterator[SkyrouteClient]:
    """A client of ``args.url``, or of a new in-process app when no URL is given."""
    if args.url:
        with SkyrouteClient(args.url, api_key=args.api_key) as client:
            yield client
        return
    from clients.cli.inprocess import InProcessService

    try:
        service = InProcessService(api_keys="")
        service.__enter__()
    except ImportError:
        raise CliError(
            "planning in this process needs the full skyroute package (pip install skyroute); "
            "or give --url of a running service",
            EXIT_USAGE,
        ) from None
    try:
        with service.client() as client:
            yield client
    finally:
        service.__exit__(None, None, None)
