"""The client a command talks through: the service at ``--url``, or the app in this process."""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from clients.cli.installed import require_planner

if TYPE_CHECKING:
    from clients.sync import SkyrouteClient

__all__ = ["add_connection_arguments", "connect"]

_READY_TIMEOUT_S = 600.0  # a cold numba cache: the kernels compile first (a minute or more)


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
def connect(args: argparse.Namespace, *, demo_map: bool = True) -> Iterator[SkyrouteClient]:
    """A client of ``args.url``, or of a new in-process app when no URL is given.

    The in-process app registers the demo map only when ``demo_map`` (building it takes a
    while) and is ready (its kernels warm) before the first request; without the planner
    installed, planning in this process is a :class:`CliError`.
    """
    if args.url:
        from clients.sync import SkyrouteClient

        with SkyrouteClient(args.url, api_key=args.api_key) as client:
            yield client
        return
    require_planner("planning in this process (without --url)", "give --url of a running service")
    from clients.cli.inprocess import InProcessService

    with InProcessService(api_keys="", demo_map=demo_map) as service, service.client() as client:
        service.wait_ready(timeout_s=_READY_TIMEOUT_S)
        yield client
