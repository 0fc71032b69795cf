"""A/B of the HTTP API: a git revision's OpenAPI document against the working tree's, prose aside.

``python -m bench.ab.openapi REV`` asks ``service.main:app`` for its OpenAPI document twice, each
in its own process: on ``REV``'s files (exported to a temporary folder, its ``service`` and
``planner`` imported) and on the working tree. Every ``description`` and ``summary`` text is
removed from both (prose may change without changing the API); what is left (paths, methods,
parameters, schemas, status codes, problem codes) is compared. It prints each difference, by
its place in the document; the exit code is 1 when there is any.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from bench.ab.trees import WORKING_TREE, check_inside, revision_tree, run_in

__all__ = ["PROSE", "differences", "document_of", "main", "without_prose"]

PROSE = frozenset({"description", "summary"})
_ASK = (
    "import json, service.main; "
    "print(json.dumps({'file': service.main.__file__, 'openapi': service.main.app.openapi()}))"
)


def document_of(tree: Path) -> dict[str, Any]:
    """The OpenAPI document of ``tree``'s app (its embedded store in a folder of its own)."""
    with tempfile.TemporaryDirectory(prefix="skyroute-openapi-ab-") as state:
        env = {"SKYROUTE_STATE_DIR": state, "SKYROUTE_API_KEYS": ""}
        answer = json.loads(run_in(tree, ["-c", _ASK], env))
    check_inside(tree, answer["file"])
    return answer["openapi"]


def without_prose(node: Any) -> Any:
    """``node`` without the ``description`` and ``summary`` texts, at any depth.

    A schema property named ``description`` (an object, not a text) stays.

    >>> without_prose({"summary": "s", "properties": {"description": {"type": "string"}}})
    {'properties': {'description': {'type': 'string'}}}
    """
    if isinstance(node, dict):
        return {
            key: without_prose(value)
            for key, value in node.items()
            if not (key in PROSE and isinstance(value, str))
        }
    if isinstance(node, list):
        return [without_prose(item) for item in node]
    return node


def differences(old: Any, new: Any, where: str = "") -> Iterator[str]:
    """Each place where ``new`` differs from ``old``, as ``where: what``.

    >>> list(differences({"a": [1, 2], "b": 1}, {"a": [1, 3], "c": 1}))
    ['/a/1: 2 -> 3', '/b: only in old', '/c: only in new']
    """
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(old.keys() | new.keys()):
            place = f"{where}/{key}"
            if key not in new:
                yield f"{place}: only in old"
            elif key not in old:
                yield f"{place}: only in new"
            else:
                yield from differences(old[key], new[key], place)
    elif isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        for index, (a, b) in enumerate(zip(old, new, strict=True)):
            yield from differences(a, b, f"{where}/{index}")
    elif old != new:
        yield f"{where or '/'}: {json.dumps(old)[:200]} -> {json.dumps(new)[:200]}"


def main(argv: Sequence[str] | None = None) -> int:
    """Print the differences of the two documents; 1 if there is any."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision")
    args = parser.parse_args(argv)
    with revision_tree(args.revision) as tree:
        old = document_of(tree)
    new = document_of(WORKING_TREE)
    found = list(differences(without_prose(old), without_prose(new)))
    schemas = new.get("components", {}).get("schemas", {})
    print(
        f"old: {args.revision}, new: the working tree; OpenAPI {new.get('openapi')}, "
        f"{len(new.get('paths', {}))} paths, {len(schemas)} schemas; {len(found)} "
        "differences once the description and summary texts are removed"
    )
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    raise SystemExit(main())
