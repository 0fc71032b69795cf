"""Read the command line's inputs: points ``X,Y`` and maps (a file, or a registered map id).

Every failure is a :class:`CliError` whose one line says what is wrong and where.

>>> parse_point("8,8"), parse_point(" 9.99, 53.55 ")
((8.0, 8.0), (9.99, 53.55))
>>> parse_point("8")
Traceback (most recent call last):
...
clients.cli.inputs.CliError: '8' is not a point: give X,Y (two numbers separated by a comma)
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "EXIT_INPUT",
    "EXIT_NOT_INSTALLED",
    "EXIT_NOT_REACHED",
    "EXIT_OK",
    "EXIT_PROBLEM",
    "EXIT_SERVICE",
    "EXIT_USAGE",
    "CliError",
    "MapInput",
    "check_output_folders",
    "load_json",
    "load_map",
    "parse_point",
]

EXIT_OK = 0  # done; for plan: the path reaches the goal
EXIT_NOT_REACHED = 1  # a plan came back but does not reach the goal (e.g. APF in a local minimum)
EXIT_USAGE = 2  # bad arguments (argparse's own code)
EXIT_INPUT = 3  # a file is missing, unreadable, not JSON, or not a map
EXIT_PROBLEM = 4  # the service rejected the problem (start inside a building, unreachable goal)
EXIT_SERVICE = 5  # the service could not be reached or did not answer in time
EXIT_NOT_INSTALLED = 6  # a part the command needs is not installed (the planner; Pillow for --png)

_MAP_ID = re.compile(r"^(demo|[0-9a-f]{64})$")


class CliError(Exception):
    """A failure the command line reports in one line, with its exit code."""

    def __init__(self, message: str, exit_code: int = EXIT_INPUT) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def parse_point(text: str) -> tuple[float, float]:
    """``"X,Y"`` as two finite floats."""
    parts = text.split(",")
    try:
        x, y = (float(part) for part in parts)
    except ValueError:
        raise CliError(
            f"{text!r} is not a point: give X,Y (two numbers separated by a comma)", EXIT_USAGE
        ) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise CliError(f"{text!r} is not a point: both numbers must be finite", EXIT_USAGE)
    return x, y


def load_json(path: Path) -> Any:
    """The JSON content of ``path``; a missing file or bad JSON says which and where."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CliError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise CliError(f"{path}: cannot read it ({error})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise CliError(
            f"{path}:{error.lineno}:{error.colno}: not valid JSON: {error.msg}"
        ) from None


def _check_map_shape(path: Path, content: Any) -> None:
    if not isinstance(content, dict):
        raise CliError(f"{path}: a map is a JSON object, not {type(content).__name__}")
    kind = content.get("type")
    if kind is not None and kind != "FeatureCollection":
        raise CliError(f"{path}: a GeoJSON map is a FeatureCollection, not a {kind}")
    if kind is None and "bounds" not in content:
        raise CliError(
            f"{path}: not a map: neither a GeoJSON FeatureCollection nor a local map with bounds"
        )
    if kind == "FeatureCollection" and not isinstance(content.get("features"), list):
        raise CliError(f"{path}: the FeatureCollection has no 'features' list")


@dataclass(frozen=True)
class MapInput:
    """A map given on the command line: a document read from ``path``, or a registered id."""

    document: Mapping[str, Any] | None = None
    map_id: str | None = None
    path: Path | None = None

    @property
    def reference(self) -> dict[str, Any]:
        """The keyword arguments that name this map in a client call."""
        return {"map": self.document} if self.document is not None else {"map_id": self.map_id}

    @property
    def label(self) -> str:
        """How messages name it: the file, or the map id."""
        return str(self.path) if self.path is not None else f"map {self.map_id}"


def load_map(argument: str) -> MapInput:
    """A GeoJSON or local-map file, else a registered map id (``demo`` or 64 hex digits)."""
    path = Path(argument)
    if path.exists() or not _MAP_ID.match(argument):
        content = load_json(path)
        _check_map_shape(path, content)
        return MapInput(document=content, path=path)
    return MapInput(map_id=argument)


def check_output_folders(*paths: Path | None) -> None:
    """Each output file's folder exists (checked before any planning, which takes a while)."""
    for path in paths:
        if path is not None and not path.parent.is_dir():
            raise CliError(f"{path}: cannot write it (no folder {path.parent})")
