"""Draws the floor plan: the import graph of planner, service and clients, folder by folder.

``python docs/floorplan.py`` prints a Mermaid flowchart of the layer folders (the planner's
layers and its facade, the service's folders, the clients) with an arrow from each folder to
every folder it imports, less the arrows that others already imply; ``--all`` keeps every
arrow. ``--write`` puts the chart into ARCHITECTURE.md between its two marker comments, and
tests/test_architecture.py fails when the two differ. The graph is grimp's, the one
``lint-imports`` checks the contracts on.
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from collections.abc import Iterable, Sequence
from pathlib import Path

import grimp

__all__ = [
    "BEGIN",
    "END",
    "chart",
    "excepted_imports",
    "folder_edges",
    "floor_plan",
    "folder_of",
    "main",
    "reduced",
    "spliced",
]

ROOT = Path(__file__).resolve().parent.parent
ARCHITECTURE = ROOT / "ARCHITECTURE.md"
BEGIN = "<!-- floorplan:begin (python docs/floorplan.py --write) -->"
END = "<!-- floorplan:end -->"
PACKAGES = ("planner", "service", "clients")
TESTS = "planner.tests"  # the planner's own unit tests: inside the package, in no layer
_LABELS = {
    "planner": "planner (facade)",
    "planner.planning": "planning.py",
    "service.main": "main.py",
}


def folder_of(module: str) -> str:
    """The layer folder a module belongs to: ``planner.timed.sipp`` -> ``planner.timed``.

    >>> folder_of("planner.timed.sipp"), folder_of("planner"), folder_of("clients.cli.main")
    ('planner.timed', 'planner', 'clients')
    """
    parts = module.split(".")
    return parts[0] if parts[0] == "clients" else ".".join(parts[:2])


def excepted_imports(pyproject: Path = ROOT / "pyproject.toml") -> set[tuple[str, str]]:
    """The module imports that the import-linter contracts let through (``ignored_imports``)."""
    contracts = tomllib.loads(pyproject.read_text())["tool"]["importlinter"]["contracts"]
    pairs = set()
    for contract in contracts:
        for line in contract.get("ignored_imports", ()):
            importer, imported = (name.strip() for name in line.split("->"))
            pairs.add((importer, imported))
    return pairs


def folder_edges(
    graph: grimp.ImportGraph, excepted: set[tuple[str, str]]
) -> tuple[set[tuple[str, str]], set[tuple[str, str]]]:
    """The (importer, imported) pairs of distinct folders that module imports join.

    First the pairs joined by ordinary imports, then those joined only by ``excepted`` ones.
    """
    edges: set[tuple[str, str]] = set()
    exceptions: set[tuple[str, str]] = set()
    for module in graph.modules:
        if module == TESTS or module.startswith(TESTS + "."):
            continue
        for imported in graph.find_modules_directly_imported_by(module):
            pair = (folder_of(module), folder_of(imported))
            if pair[0] != pair[1]:
                (exceptions if (module, imported) in excepted else edges).add(pair)
    return edges, exceptions - edges


def _reached(edges: set[tuple[str, str]]) -> dict[str, set[str]]:
    """What each folder reaches through one or more arrows."""
    below: dict[str, set[str]] = {}
    for a, b in edges:
        below.setdefault(a, set()).add(b)
        below.setdefault(b, set())
    reached = {}
    for start in below:
        seen: set[str] = set()
        todo = list(below[start])
        while todo:
            here = todo.pop()
            if here not in seen:
                seen.add(here)
                todo += below[here]
        reached[start] = seen
    return reached


def reduced(edges: Iterable[tuple[str, str]]) -> set[tuple[str, str]]:
    """The arrows left once those that a path through a folder between the two implies are dropped.

    A folder ``c`` is between ``a`` and ``b`` when ``a`` imports it, it reaches ``b``, and
    neither ``a`` nor ``b`` lies in one import cycle with it. Without cycles this is the
    transitive reduction; arrows inside a cycle are all kept, so none of them hides another.

    >>> sorted(reduced({("a", "b"), ("b", "c"), ("a", "c")}))
    [('a', 'b'), ('b', 'c')]
    >>> sorted(reduced({("a", "b"), ("b", "c"), ("c", "b"), ("a", "c")}))
    [('a', 'b'), ('a', 'c'), ('b', 'c'), ('c', 'b')]
    """
    edges = set(edges)
    reached = _reached(edges)

    def between(a: str, c: str, b: str) -> bool:
        return b in reached[c] and a not in reached[c] and c not in reached[b]

    return {
        (a, b) for a, b in edges if not any(between(a, c, b) for x, c in edges if x == a and c != b)
    }


def _node(folder: str) -> str:
    return folder.replace(".", "_")


def chart(edges: Iterable[tuple[str, str]], exceptions: Iterable[tuple[str, str]] = ()) -> str:
    """The Mermaid flowchart: one subgraph per package, importers above what they import.

    The ``exceptions`` (imports a contract lets through) are dotted arrows.
    """
    edges, exceptions = sorted(edges), sorted(exceptions)
    folders = sorted({f for edge in [*edges, *exceptions] for f in edge})
    lines = ["flowchart TD"]
    for package in PACKAGES:
        inside = [f for f in folders if f.split(".")[0] == package]
        if package == "clients":
            lines += [f'    {_node(f)}["{f}"]' for f in inside]
            continue
        lines.append(f'    subgraph {package}_folders["{package}/"]')
        for folder in inside:
            label = _LABELS.get(folder, folder.split(".")[-1])
            lines.append(f'        {_node(folder)}["{label}"]')
        lines.append("    end")
    lines += [f"    {_node(a)} --> {_node(b)}" for a, b in edges]
    lines += [f"    {_node(a)} -. excepted .-> {_node(b)}" for a, b in exceptions]
    return "\n".join(lines) + "\n"


def spliced(document: str, drawn: str) -> str:
    """``document`` with the chart between its markers replaced by ``drawn``."""
    start, end = document.index(BEGIN) + len(BEGIN), document.index(END)
    return document[:start] + "\n```mermaid\n" + drawn + "```\n" + document[end:]


def floor_plan(*, every_arrow: bool = False) -> str:
    """The chart of this checkout's packages: the arrows not implied, or ``every_arrow``."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))  # this checkout's packages, installed or not
    graph = grimp.build_graph(*PACKAGES, cache_dir=None)
    edges, exceptions = folder_edges(graph, excepted_imports())
    return chart(edges if every_arrow else reduced(edges), exceptions)


def main(argv: Sequence[str] | None = None) -> None:
    """Print the floor plan, or with ``--write`` put it into ARCHITECTURE.md."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="replace ARCHITECTURE.md's chart")
    parser.add_argument("--all", action="store_true", help="keep the implied arrows too")
    args = parser.parse_args(argv)
    drawn = floor_plan(every_arrow=args.all)
    if args.write:
        ARCHITECTURE.write_text(spliced(ARCHITECTURE.read_text(), drawn))
    else:
        print(drawn, end="")


if __name__ == "__main__":
    main()
