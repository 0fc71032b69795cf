"""ARCHITECTURE.md's chart is what ``python docs/floorplan.py`` draws from the code today."""

import ast
import re
import tomllib
from functools import cache
from itertools import pairwise

import grimp

from docs import floorplan


def test_the_chart_in_architecture_md_is_the_commands_output():
    document = floorplan.ARCHITECTURE.read_text()
    drawn = floorplan.floor_plan()
    assert floorplan.spliced(document, drawn) == document, "run: python docs/floorplan.py --write"


def test_the_chart_has_every_layer_and_the_planners_chain():
    drawn = floorplan.floor_plan()
    for folder in (
        "core",
        "geometry",
        "datasets",
        "search",
        "moving",
        "problem",
        "static",
        "timed",
        "replan",
        "fleet",
        "routes",
        "flows",
        "store",
    ):
        assert f'["{folder}"]' in drawn
    chain = ["fleet", "planning", "timed", "static", "problem", "moving", "geometry"]
    for upper, lower in pairwise(chain):
        assert f"planner_{upper} --> planner_{lower}\n" in drawn
    for upper, lower in (("warmup", "replan"), ("replan", "timed")):  # the closed loop's
        assert f"planner_{upper} --> planner_{lower}\n" in drawn
    assert "clients -. excepted .-> service_main" in drawn  # the CLI's in-process mode


def test_implied_arrows_go_and_arrows_in_a_cycle_stay():
    layered = {("a", "b"), ("b", "c"), ("a", "c"), ("c", "d"), ("a", "d")}
    assert floorplan.reduced(layered) == {("a", "b"), ("b", "c"), ("c", "d")}
    knot = {("x", "y"), ("y", "x"), ("x", "z"), ("y", "z"), ("w", "x"), ("w", "y")}
    # x and y import each other: both their arrows stay, and w keeps its arrow to each;
    # z below the knot is reached from either, so both arrows to it stay too
    assert floorplan.reduced(knot) == knot


def test_folders_and_the_contracts_exceptions():
    assert floorplan.folder_of("planner.static.taut.tautening") == "planner.static"
    assert floorplan.folder_of("service.main") == "service.main"
    assert floorplan.folder_of("clients.cli.inprocess") == "clients"
    assert ("clients.cli.inprocess", "service.main") in floorplan.excepted_imports()


def test_splicing_replaces_only_the_marked_block():
    document = f"intro\n{floorplan.BEGIN}\nold chart\n{floorplan.END}\noutro\n"
    spliced = floorplan.spliced(document, "flowchart TD\n")
    assert (
        spliced
        == f"intro\n{floorplan.BEGIN}\n```mermaid\nflowchart TD\n```\n{floorplan.END}\noutro\n"
    )


@cache
def _service_folder_edges() -> frozenset[tuple[str, str]]:
    graph = grimp.build_graph(*floorplan.PACKAGES, cache_dir=None)
    edges, _ = floorplan.folder_edges(graph, floorplan.excepted_imports())
    return frozenset(
        (a, b) for a, b in edges if a.startswith("service.") and b.startswith("service.")
    )


def test_the_service_folders_form_no_cycle():
    edges = _service_folder_edges()
    below: dict[str, set[str]] = {}
    for a, b in edges:
        below.setdefault(a, set()).add(b)
    for start in below:  # depth-first from each folder: it never comes back to itself
        seen, todo = set(), list(below[start])
        while todo:
            here = todo.pop()
            assert here != start, f"{start} imports itself through {sorted(seen)}"
            if here not in seen:
                seen.add(here)
                todo += below.get(here, ())
    assert ("service.app", "service.maps") in edges  # the graph is the real one


def test_the_service_layers_contract_names_every_service_folder():
    contracts = tomllib.loads((floorplan.ROOT / "pyproject.toml").read_text())["tool"][
        "importlinter"
    ]["contracts"]
    (layers,) = [c["layers"] for c in contracts if c["name"].startswith("service layers")]
    named = {name.strip() for layer in layers for name in re.split(r"[|:]", layer)}
    folders = {folder for edge in _service_folder_edges() for folder in edge}
    assert folders <= named, f"add {sorted(folders - named)} to the service layers contract"


# tests/ goes through the facade like every module outside planner/ (the planner's own unit
# tests are in planner/tests/). These four reach inside on purpose: two inject a fault into one
# stage (a mission held in the fleet planner, a warm-up whose compile children never end), two
# test the benchmarks' stage A/Bs with the stage's own inputs.
REACHING_INSIDE = {
    "tests/service/test_fleet_route.py": {"planner.fleet.maps"},
    "tests/e2e/stuck_warm_up.py": {"planner.warmup.workers"},
    "tests/bench/test_taut_ab.py": {"planner.geometry.edges", "planner.static.taut.tautening"},
    "tests/bench/test_floor_keeping.py": {"planner.geometry.world"},
}


def _planner_submodules_imported(path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0:
            names.add(node.module or "")
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return {name for name in names if name.startswith("planner.")}


def test_tests_import_only_the_facade_but_for_the_named_few():
    tests = floorplan.ROOT / "tests"
    reaching = {}
    for path in sorted(tests.rglob("*.py")):
        inside = _planner_submodules_imported(path)
        if inside:
            reaching[str(path.relative_to(floorplan.ROOT))] = inside
    assert reaching == REACHING_INSIDE
