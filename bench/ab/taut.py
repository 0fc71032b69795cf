"""A/B of the taut pass: a git revision's against the working tree's, on the Hamburg pairs.

``python -m bench.ab.taut REV [dataset ...] [--pairs N]`` loads the taut pass of ``REV``
(``planner/taut*.py`` from ``git show``, as a package of its own) beside the working tree's, and
plans the Hamburg suite's pairs (both samplings, its seeds) with ``astar_apf`` and
``astar_smooth`` under each, interleaved pair by pair in one process (the order alternating),
so that load hits them alike. It prints, per map, sampling and planner, the median gap to the
shortest path at the same minimum clearance (:mod:`bench.suites.hamburg_gaps`) under each, the
median of the per-pair length ratios, and the medians of the per-pair ratios (new over old) of the
whole call's time and of the taut pass's own (every ``tauten`` call of the plan, timed round it),
with the taut pass's median time under each.
"""

from __future__ import annotations

import argparse
import importlib
import math
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from bench.common.datasets import HAMBURG_DATASETS, data_root, load_footprints
from bench.common.timing import median
from bench.scenarios.hamburg_pairs import PairOutcome, plan_pairs, sample_pairs
from bench.suites.hamburg_gaps import measure_gaps
from planner import Algorithm, UAVConfig, build_map, warm_up
from planner.static.taut import weighed
from planner.static.taut.tautening import tauten

__all__ = ["main", "tauten_at"]

_ALGORITHMS = (Algorithm.ASTAR_APF, Algorithm.ASTAR_SMOOTH)


# what a revision's pass imports from below it that has moved since: (then, now)
_MOVED = (
    (
        "from planner.geometry.edges import _crosses\n",
        "from planner.geometry.primitives import crosses as _crosses\n",
    ),
)


def tauten_at(revision: str, folder: Path) -> Callable[..., Any]:
    """The ``tauten`` of ``revision``, its taut pass's modules copied into ``folder``.

    The copy's ``Walls`` named tuple is renamed ``OldWalls``: numba types two named-tuple
    classes of one name alike, so each kernel call of the copy fell back to the slow
    dispatch (about 8 ms more per plan; the same code on both sides read 0.23x). Its imports
    of names that have moved below the pass since (:data:`_MOVED`) are pointed to where they
    are now.
    """
    root = Path(__file__).resolve().parents[2]
    listed = subprocess.run(
        ["git", "ls-tree", "-r", "--name-only", revision, "planner/"],
        cwd=root,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    package = folder / "taut_old"
    package.mkdir()
    (package / "__init__.py").write_text("")
    # Since the floor plan the pass is planner/static/taut/; before it, planner/taut*.py.
    layered = [n for n in listed if n.startswith("planner/static/taut/")]
    names = layered or [n for n in listed if n.count("/") == 1 and Path(n).name.startswith("taut")]
    prefix, local = (
        ("planner.static.taut.", "taut_old.") if layered else ("planner.taut", "taut_old.taut")
    )
    for name in names:
        text = subprocess.run(
            ["git", "show", f"{revision}:{name}"],
            cwd=root,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        for then, now in _MOVED:
            text = text.replace(then, now)
        text = re.sub(r"\bWalls\b", "OldWalls", text.replace(prefix, local))
        (package / Path(name).name).write_text(text)
    sys.path.insert(0, str(folder))
    return importlib.import_module("taut_old.tautening").tauten


_Key = tuple[str, int, str]  # sampling, pair, planner


def _plan(
    city: Any, pair: tuple[Any, Any], sampling: str, k: int, taut: Callable[..., Any]
) -> list[tuple[PairOutcome, float]]:
    """Plan ``pair`` with each planner, ``taut`` as the taut pass: (outcome, taut pass ms)."""
    spent = [0.0]

    def timed_taut(*args: Any, **kwargs: Any) -> Any:
        started = time.perf_counter()
        try:
            return taut(*args, **kwargs)
        finally:
            spent[0] += (time.perf_counter() - started) * 1e3

    weighed.tauten = timed_taut  # the taut pass its caller (the weighed pass) runs
    planned = []
    for algorithm in _ALGORITHMS:
        spent[0] = 0.0
        (outcome,) = plan_pairs(city, [pair], sampling, algorithms=(algorithm,))
        planned.append((replace(outcome, pair=k), spent[0]))
    weighed.tauten = tauten
    return planned


def _dataset(
    name: str, pairs: int, variants: dict[str, Callable[..., Any]], *, gaps: bool = True
) -> None:
    """Plan, measure and print one map's rows."""
    root = data_root()
    assert root is not None, "no benchmark data"
    footprints = load_footprints(root, name)
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    required = UAVConfig().required_clearance_m
    samplings = {
        "anywhere": sample_pairs(city, pairs, 7, required_m=required, open_space=False),
        "open space": sample_pairs(city, pairs, 8, required_m=required, open_space=True),
    }
    outcomes: dict[str, list[PairOutcome]] = {v: [] for v in variants}
    taut_ms: dict[str, dict[_Key, float]] = {v: {} for v in variants}
    for function in variants.values():  # warm: kernels compiled, fields cached
        _plan(city, samplings["open space"][0], "warm-up", 0, function)
    for sampling, chosen in samplings.items():
        for k, pair in enumerate(chosen):
            order = list(variants) if k % 2 == 0 else list(variants)[::-1]
            for variant in order:
                for outcome, spent in _plan(city, pair, sampling, k, variants[variant]):
                    outcomes[variant].append(outcome)
                    taut_ms[variant][(sampling, k, outcome.algorithm)] = spent
    for variant in variants if gaps else ():
        outcomes[variant] = measure_gaps(footprints, outcomes[variant], workers=2)
    old, new = outcomes["old"], outcomes["new"]
    for sampling in samplings:
        for algorithm in (a.value for a in _ALGORITHMS):
            pick = [
                (o, n)
                for o, n in zip(old, new, strict=True)
                if o.sampling == sampling and o.algorithm == algorithm and o.reached and n.reached
            ]
            gap = [_gap(x for x, _ in pick), _gap(y for _, y in pick)]
            length = median([n.length_m / o.length_m for o, n in pick])
            call = median([n.call_ms / o.call_ms for o, n in pick])
            keys = [(sampling, o.pair, algorithm) for o, _ in pick]
            taut = [median([taut_ms[v][key] for key in keys]) for v in ("old", "new")]
            taut_ratio = median([taut_ms["new"][key] / taut_ms["old"][key] for key in keys])
            clear = [
                median([x.min_clearance_m for x, _ in pick]),
                median([y.min_clearance_m for _, y in pick]),
            ]
            print(
                f"| {name} | {sampling} | {algorithm} | {len(pick)} | {gap[0]} | "
                f"{gap[1]} | {length:.4f} | {call:.3f} | {taut[0]:.3f} | {taut[1]:.3f} | "
                f"{taut_ratio:.3f} | {clear[0]:.2f} | {clear[1]:.2f} |",
                flush=True,
            )


def _gap(outcomes: Any) -> str:
    """The median gap (%) of ``outcomes``, or a dash where it was not measured."""
    values = [o.gap * 100 for o in outcomes if not math.isnan(o.gap)]
    return f"{median(values):.2f}" if values else "-"


def main(argv: Sequence[str] | None = None) -> None:
    """Print the A/B table for the given maps."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision")
    parser.add_argument("datasets", nargs="*", default=list(HAMBURG_DATASETS))
    parser.add_argument("--pairs", type=int, default=50)
    parser.add_argument("--no-gaps", action="store_true", help="length and call time only")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        variants = {"old": tauten_at(args.revision, Path(folder)), "new": tauten}
        warm_up()
        print(
            "| map | sampling | planner | paths | gap old % | gap new % | length new/old |"
            " call new/old | taut old ms | taut new ms | taut new/old | min clear old m |"
            " min clear new m |"
        )
        print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for name in args.datasets:
            _dataset(name, args.pairs, variants, gaps=not args.no_gaps)


if __name__ == "__main__":
    main()
