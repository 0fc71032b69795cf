"""The benchmark command: run the suites side by side and write BENCHMARKS.md.

::

    python -m bench.run                       # every suite, full samples -> BENCHMARKS.md
    python -m bench.run --quick               # smoke run (about a minute) -> stdout
    python -m bench.run --only hamburg        # one suite (repeat --only for more) -> stdout
    python -m bench.run --only service        # the HTTP service: overhead and wrk throughput
    python -m bench.run --only overload       # 64 heavy plans at once; 401s; hostile clients
    python -m bench.run --only ablation       # which part of astar_apf buys what
    python -m bench.run --only completeness   # solved share of exactly joined pairs
    python -m bench.run --only moving         # moving obstacles: scenario suite, plan times
    python -m bench.run --only fleet          # fleets on Hamburg, two replicas racing on Redis
    python -m bench.run --only city           # city maps: registration, flights, equality
    python -m bench.run --quick --output x.md # anything, to a file

Only the full run of every suite writes BENCHMARKS.md by default, so that a smoke run never
replaces the published figures. Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import subprocess
import sys
import time
import traceback
from importlib import metadata
from pathlib import Path
from typing import Any

from bench.common.datasets import data_root
from bench.reports.document import RunInfo, SuiteResults, render
from bench.suites import ablation as ablation_suite
from bench.suites import city as city_suite
from bench.suites import completeness as completeness_suite
from bench.suites import fleet as fleet_suite
from bench.suites import hamburg as hamburg_suite
from bench.suites import moving as moving_suite
from bench.suites import movingai as movingai_suite
from bench.suites import overload as overload_suite
from bench.suites import paper as paper_suite
from bench.suites import service as service_suite

__all__ = ["main"]

PROJECT = Path(__file__).resolve().parent.parent
SUITES = (
    "movingai",
    "hamburg",
    "paper",
    "service",
    "overload",
    "ablation",
    "completeness",
    "moving",
    "fleet",
    "city",
)
NEEDS_DATA = {"movingai", "hamburg", "ablation", "completeness", "moving", "fleet", "city"}
# suite -> (its label in the report's wall times, its module: run(root, quick=, log=))
RUNNERS: dict[str, tuple[str, Any]] = {
    "movingai": ("Moving AI", movingai_suite),
    "hamburg": ("Hamburg", hamburg_suite),
    "paper": ("paper case", paper_suite),
    "service": ("service", service_suite),
    "overload": ("overload", overload_suite),
    "ablation": ("ablation", ablation_suite),
    "completeness": ("completeness", completeness_suite),
    "moving": ("moving", moving_suite),
    "fleet": ("fleet", fleet_suite),
    "city": ("city", city_suite),
}
PACKAGES = (
    "numpy",
    "numba",
    "scipy",
    "shapely",
    "pyastar2d",
    "scikit-image",
    "extremitypathfinder",
)


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _git(*args: str) -> str:
    try:
        done = subprocess.run(
            ["git", *args], cwd=PROJECT, capture_output=True, text=True, check=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return done.stdout.strip()


def _revision() -> str:
    """The commit of the tree, and whether planner/ or bench/ differ from it."""
    commit = _git("rev-parse", "--short", "HEAD")
    dirty = [
        f"{folder}/" for folder in ("planner", "bench") if _git("status", "--porcelain", folder)
    ]
    if dirty and commit != "unknown":
        commit += f" (with uncommitted changes in {' and '.join(dirty)})"
    return commit


def _machine(load_before: tuple[float, float, float], commit: str) -> list[tuple[str, str]]:
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load_after = os.getloadavg()
    now = _revision()
    if now != commit:
        commit += f" (the tree moved to {now} during the run; the code was loaded at the start)"
    return [
        ("nproc", str(usable)),
        ("CPU", _cpu_model()),
        ("OS", f"{platform.system()} {platform.release()}"),
        ("load average (1, 5, 15 min) at start", ", ".join(f"{v:.2f}" for v in load_before)),
        ("load average (1, 5, 15 min) at end", ", ".join(f"{v:.2f}" for v in load_after)),
        ("git commit measured (at the start)", commit),
    ]


def _versions() -> list[tuple[str, str]]:
    found = [("python", platform.python_version())]
    for name in PACKAGES:
        try:
            found.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            found.append((name, "not installed"))
    return found


def _parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m bench.run", description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="small samples, a few minutes")
    parser.add_argument(
        "--only", action="append", choices=SUITES, help="run only this suite (repeatable)"
    )
    parser.add_argument(
        "--output", help="where to write the Markdown ('-' for stdout); see the module docstring"
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    """Run the chosen suites and write the report; returns the exit status."""
    args = _parse(argv)
    chosen = tuple(args.only) if args.only else SUITES
    root = data_root()
    if root is None and NEEDS_DATA & set(chosen):
        print(
            "benchmark data not found: put it at ../shared/benchmarks or set SKYROUTE_BENCH_DATA",
            file=sys.stderr,
        )
        return 2
    full = not args.quick and chosen == SUITES
    output = args.output or (str(PROJECT / "BENCHMARKS.md") if full else "-")
    started = time.perf_counter()
    load_before = os.getloadavg()
    commit = _revision()

    def log(message: str) -> None:
        print(f"[{time.perf_counter() - started:7.1f} s] {message}", file=sys.stderr, flush=True)

    seconds: dict[str, float] = {}
    results: dict[str, Any] = {}
    failed: list[str] = []
    for suite in chosen:
        label, module = RUNNERS[suite]
        begun = time.perf_counter()
        try:
            results[suite] = module.run(root, quick=args.quick, log=log)
        except Exception:  # one suite's failure must not lose the figures of the others
            log(f"{label} FAILED, left out of the report:\n{traceback.format_exc()}")
            failed.append(label)
        log(f"{label} done")
        seconds[label] = time.perf_counter() - begun
    seconds["total"] = time.perf_counter() - started
    command = "python -m bench.run" + (" --quick" if args.quick else "")
    command += "".join(f" --only {name}" for name in args.only or ())
    command += f" --output {args.output}" if args.output else ""
    info = RunInfo(
        command=command,
        date=dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        machine=_machine(load_before, commit),
        versions=_versions(),
        seconds=seconds,
        quick=args.quick,
    )
    text = render(info, SuiteResults(**results))
    if output == "-":
        sys.stdout.write(text)
    else:
        target = Path(output)
        target.write_text(text)
        log(f"wrote {target}")
    if failed:
        log(f"failed suites (not in the report): {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
