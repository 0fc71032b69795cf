"""Whether the planner is installed: the full skyroute package, or the client alone.

The client alone (``pip install ./clients``) plans with ``--url`` only. The commands that need
the planner and the service (``serve``, ``demo``, planning in this process) check first, and
say how to install them instead of failing to import them.
"""

from __future__ import annotations

import importlib.util

from clients.cli.inputs import EXIT_NOT_INSTALLED, CliError

__all__ = ["has_planner", "require_planner"]


def has_planner() -> bool:
    """Whether the planner and the service can be imported (found, not imported: that is slow)."""
    return all(importlib.util.find_spec(name) is not None for name in ("planner", "service"))


def require_planner(doing: str, otherwise: str = "") -> None:
    """Raise a :class:`CliError` (exit code 6) saying what needs the planner, unless it is here."""
    if has_planner():
        return
    alternative = f"; or {otherwise}" if otherwise else ""
    raise CliError(
        f"{doing} needs the full skyroute package (the planner and the service), and this is "
        f"the client alone: pip install skyroute (in a checkout of skyroute: pip install -e .)"
        f"{alternative}",
        EXIT_NOT_INSTALLED,
    )
