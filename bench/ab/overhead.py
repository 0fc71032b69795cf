"""A/B of the warm ``POST /v1/plan`` overhead: a git revision's service against the working tree's.

``python -m bench.ab.overhead REV [--pairs N] [--passes K]`` exports ``REV`` (``git archive``)
into a temporary folder and runs ``uvicorn service.main:app`` from it beside one from the
working tree (one worker each, on 127.0.0.1), registers the raw Hamburg 1 km2 file on both,
and sends the service suite's seeded pairs (:func:`bench.suites.service.hamburg_requests`) to
one and then the other, pair by pair, the order alternating, each on its own kept-alive
connection, so that the load of a shared machine falls on both alike. A request's overhead is
the service suite's: the client's latency less the answer's ``Server-Timing`` ``plan``.

It prints, per pass and over all of them, the median overhead and planner time of each side
and the medians of the per-request ratios new / old (the same pair in the same pass), and on
how many requests the two answers' waypoints differ. The exported tree's server first runs
once, untimed, to fill its cold numba cache (a minute or two).

Its resolution: with ``REV`` = ``HEAD`` and a clean tree (the same code on both sides) the
overhead ratio came out 0.965 and 0.976 on a 2-core machine, so a change of less than about
4 % is not told apart from nothing.
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import subprocess
import tarfile
import tempfile
from collections.abc import Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.common.datasets import needed_data_root
from bench.common.service_process import REQUEST_TIMEOUT_S, Server, plan_body, register_everywhere
from bench.common.service_process import start_server as start
from bench.common.timing import median, median_ratio, percentile
from bench.suites.service import hamburg_requests, timed_plan

__all__ = ["Sample", "export_tree", "main", "summary_rows"]

Point = tuple[float, float]
_SIDES = ("old", "new")
_COLD_START_S = 600.0  # a cold numba cache compiles every kernel before /readyz, under load


@dataclass(frozen=True)
class Sample:
    """One request of one side: its pass and pair, latency and planner time (ms), waypoints."""

    passed: int
    pair: int
    latency_ms: float
    planner_ms: float
    waypoints: Any

    @property
    def overhead_ms(self) -> float:
        """Latency less the planner's time: HTTP, validation, conversion, JSON."""
        return self.latency_ms - self.planner_ms


def export_tree(revision: str, folder: Path) -> Path:
    """The project's files at ``revision``, unpacked into ``folder`` (``git archive``)."""
    project = Path(__file__).resolve().parents[2]
    archive = folder / "tree.tar"
    subprocess.run(
        ["git", "archive", "--format=tar", f"--output={archive}", revision],
        cwd=project,
        check=True,
        capture_output=True,
    )
    tree = folder / "tree"
    with tarfile.open(archive) as bundle:
        bundle.extractall(tree, filter="data")
    archive.unlink()
    return tree


def _fill_cache(tree: Path, map_body: Any, pairs: Sequence[tuple[Point, Point]]) -> None:
    """Run ``tree``'s server once, untimed, so that its numba cache is full.

    The measured server then loads its kernels from the cache, as the working tree's does,
    instead of holding the compiler's leftovers.
    """
    with start(1, tree=tree, startup_timeout_s=_COLD_START_S) as server:
        map_id = register_everywhere(server, map_body)["map_id"]
        for start_point, goal in pairs:
            timed_plan(server, plan_body(map_id, start_point, goal))


def _interleaved(
    servers: dict[str, Server], bodies: dict[str, list[bytes]], passes: int
) -> tuple[dict[str, list[Sample | None]], int]:
    """Every pair on both sides, the order alternating; per side its samples (None: failed)."""
    connections = {
        side: http.client.HTTPConnection(s.host, s.port, REQUEST_TIMEOUT_S)
        for side, s in servers.items()
    }
    samples: dict[str, list[Sample | None]] = {side: [] for side in servers}
    try:
        for side in servers:  # untimed: connection, map fields, kernels
            for body in bodies[side][:3]:
                timed_plan(servers[side], body, connections[side])
        for passed in range(passes):
            for pair in range(len(bodies["old"])):
                order = _SIDES if (pair + passed) % 2 == 0 else _SIDES[::-1]
                for side in order:
                    timed = timed_plan(servers[side], bodies[side][pair], connections[side])
                    samples[side].append(
                        None
                        if timed is None
                        else Sample(passed, pair, timed[0], timed[1], _waypoints(timed[2]))
                    )
    finally:
        for connection in connections.values():
            connection.close()
    differ = sum(
        o is not None and n is not None and o.waypoints != n.waypoints
        for o, n in zip(samples["old"], samples["new"], strict=True)
    )
    return samples, differ


def _waypoints(content: bytes) -> Any:
    return json.loads(content)["waypoints"]


def summary_rows(samples: dict[str, list[Sample | None]]) -> list[list[str]]:
    """Per pass, then over all: requests both answered, medians per side, per-request ratios."""
    both = [
        (o, n)
        for o, n in zip(samples["old"], samples["new"], strict=True)
        if o is not None and n is not None
    ]
    passes = sorted({o.passed for o, _ in both})
    groups = [(str(p + 1), [(o, n) for o, n in both if o.passed == p]) for p in passes]
    rows = []
    for label, chosen in [*groups, ("all", both)]:
        old, new = [o for o, _ in chosen], [n for _, n in chosen]
        rows.append(
            [
                label,
                str(len(chosen)),
                f"{median([s.overhead_ms for s in old]):.2f}",
                f"{median([s.overhead_ms for s in new]):.2f}",
                f"{median_ratio([s.overhead_ms for s in new], [s.overhead_ms for s in old]):.3f}",
                f"{median([s.planner_ms for s in old]):.2f}",
                f"{median([s.planner_ms for s in new]):.2f}",
                f"{median_ratio([s.planner_ms for s in new], [s.planner_ms for s in old]):.3f}",
            ]
        )
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    """Print the A/B table of the overhead of ``REV`` against the working tree."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision")
    parser.add_argument("--pairs", type=int, default=60)
    parser.add_argument("--passes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=11)
    args = parser.parse_args(argv)
    root = needed_data_root()
    requests = hamburg_requests(root, args.pairs, args.seed)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="skyroute-overhead-ab-") as folder, ExitStack() as up:
        tree = export_tree(args.revision, Path(folder))
        _fill_cache(tree, requests.map_body, requests.lonlat_pairs[:3])
        servers = {
            "old": up.enter_context(start(1, tree=tree, startup_timeout_s=_COLD_START_S)),
            "new": up.enter_context(start(1, startup_timeout_s=_COLD_START_S)),
        }
        bodies = {}
        for side, server in servers.items():
            map_id = register_everywhere(server, requests.map_body)["map_id"]
            bodies[side] = [plan_body(map_id, s, g) for s, g in requests.lonlat_pairs]
        samples, differ = _interleaved(servers, bodies, args.passes)
    load_after = os.getloadavg()
    print(
        f"old: {args.revision}, new: the working tree; {args.pairs} Hamburg 1 km2 pairs "
        f"(seed {args.seed}), {args.passes} passes; load average (1 min) {load_before[0]:.2f} "
        f"before, {load_after[0]:.2f} after"
    )
    print(
        "| pass | requests | overhead old ms | overhead new ms | overhead new/old |"
        " planner old ms | planner new ms | planner new/old |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for row in summary_rows(samples):
        print("| " + " | ".join(row) + " |")
    for side in _SIDES:
        kept = [s.overhead_ms for s in samples[side] if s is not None]
        failed = sum(s is None for s in samples[side])
        print(f"{side}: overhead p90 {percentile(kept, 90):.2f} ms, {failed} requests failed")
    print(f"answers whose waypoints differ: {differ} of {len(samples['old'])} requests")


if __name__ == "__main__":
    main()
