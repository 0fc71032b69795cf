"""A cold first start: ``skyroute serve`` on an empty numba cache until ``/readyz`` answers 200.

::

    python -m bench.suites.cold_start                # 3 cold starts of this tree: median
    python -m bench.suites.cold_start --tree ../old  # the same for another checkout (before)
    python -m bench.suites.cold_start --sigterm 10   # SIGTERM 10 s into a cold warm-up: exit time
    python -m bench.suites.cold_start --steps        # each warm-up group's compile, its kernels

Each start gets a fresh ``NUMBA_CACHE_DIR`` and state folder. ``/readyz`` is polled every
0.1 s; once it first answers, one plan is sent (``POST /v1/plan`` on the demo map): its status
and time say whether it was turned away at once. The rest of the machine's load is measured
beside (the CPU time ``/proc/stat`` counts, less the service's own): on a shared machine the
service's CPU time says what two idle cores would take. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import http.client
import json
import math
import os
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from bench.common.markdown import num, table
from bench.common.timing import median
from bench.suites.compile_steps import compile_steps

__all__ = ["StartRow", "cold_start", "main"]

TREE = Path(__file__).resolve().parents[2]
HOST = "127.0.0.1"
_POLL_S = 0.1
_GIVE_UP_S = 600.0
_SERVE = "from clients.cli.main import main; raise SystemExit(main())"
_PLAN = json.dumps({"map_id": "demo", "start": [8, 8], "goal": [392, 388]}).encode()


@dataclass(frozen=True)
class StartRow:
    """One cold start: when it served, when it was ready, the plan sent meanwhile, the CPU."""

    serving_s: float  # first answer of /readyz (any status)
    ready_s: float  # first 200 of /readyz (nan if stopped before)
    warming_seen: tuple[str, ...]  # the distinct "done/total" of the warming answers
    plan_status: int
    plan_code: str
    plan_s: float
    server_cpu_s: float  # the server's and its children's
    others_cores: float  # the rest of the machine, in cores on average
    exit_s: float  # from SIGTERM to exit (nan without one)
    log: tuple[str, ...]  # the server's warm-up lines


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


def _busy_s() -> float:
    """CPU seconds every core of the machine has been busy since boot (``/proc/stat``)."""
    fields = [int(value) for value in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    idle = fields[3] + fields[4]
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _get(port: int, method: str, path: str, body: bytes | None = None) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection(HOST, port, timeout=120)
    try:
        conn.request(method, path, body=body, headers={"Content-Type": "application/json"})
        response = conn.getresponse()
        return response.status, response.read()
    finally:
        conn.close()


def _warming(content: bytes) -> str | None:
    try:
        body = json.loads(content)
    except ValueError:
        return None
    if isinstance(body, dict) and body.get("status") == "warming":
        return f"{body['done']}/{body['total']}"
    return None


def _plan(port: int) -> tuple[int, str, float]:
    started = time.monotonic()
    status, content = _get(port, "POST", "/v1/plan", _PLAN)
    code = json.loads(content).get("code", "") if status != 200 else ""
    return status, code, time.monotonic() - started


def _stop(process: subprocess.Popen[bytes], signalled_at: float) -> float:
    """Seconds from ``signalled_at`` until it exits (inf: killed after 120 s)."""
    try:
        process.wait(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        return math.inf
    return time.monotonic() - signalled_at


@dataclass
class _Watch:
    """What the polling saw of one start."""

    started: float = field(default_factory=time.monotonic)
    serving_s: float = math.nan
    ready_s: float = math.nan
    exit_s: float = math.nan
    seen: list[str] = field(default_factory=list)
    plan: list[tuple[int, str, float]] = field(default_factory=list)

    def poll(self, port: int, planner: list[threading.Thread]) -> bool:
        """One look at /readyz (the plan sent at the first answer); whether it is ready."""
        try:
            status, content = _get(port, "GET", "/readyz")
        except OSError:
            return False
        if math.isnan(self.serving_s):
            self.serving_s = time.monotonic() - self.started
            planner.append(threading.Thread(target=lambda: self.plan.append(_plan(port))))
            planner[0].start()
        progress = _warming(content)
        if progress is not None and progress not in self.seen:
            self.seen.append(progress)
        if status == 200 and math.isnan(self.ready_s):
            self.ready_s = time.monotonic() - self.started
        return status == 200


def _watch(process: subprocess.Popen[bytes], port: int, sigterm_after_s: float | None) -> _Watch:
    watch, planner = _Watch(), []
    while time.monotonic() - watch.started < _GIVE_UP_S and process.poll() is None:
        if sigterm_after_s is not None and time.monotonic() - watch.started > sigterm_after_s:
            signalled = time.monotonic()
            process.send_signal(signal.SIGTERM)
            watch.exit_s = _stop(process, signalled)
            break
        if watch.poll(port, planner) and sigterm_after_s is None:
            break
        time.sleep(_POLL_S)
    for thread in planner:
        thread.join(120)
    return watch


def cold_start(tree: Path = TREE, sigterm_after_s: float | None = None) -> StartRow:
    """Start ``skyroute serve`` of ``tree`` on an empty cache, until ready (or SIGTERM)."""
    port = _free_port()
    with tempfile.TemporaryDirectory(prefix="skyroute-cold-") as folder:
        path = os.pathsep.join(filter(None, [str(tree), os.environ.get("PYTHONPATH")]))
        env = {
            **os.environ,
            "NUMBA_CACHE_DIR": f"{folder}/numba",
            "PYTHONPATH": path,
            "SKYROUTE_STATE_DIR": f"{folder}/state",
            "SKYROUTE_API_KEYS": "",
        }
        log_path = Path(folder) / "server.log"
        busy, cpu = _busy_s(), _children_cpu_s()
        with log_path.open("wb") as log:
            process = subprocess.Popen(
                [sys.executable, "-c", _SERVE, "serve", "--host", HOST, "--port", str(port)],
                cwd=tree,
                env=env,
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
            try:
                watch = _watch(process, port, sigterm_after_s)
            finally:
                if process.poll() is None:
                    process.send_signal(signal.SIGTERM)
                    _stop(process, time.monotonic())
        own = _children_cpu_s() - cpu
        others = max(0.0, (_busy_s() - busy - own) / (time.monotonic() - watch.started))
        lines = [
            line
            for line in log_path.read_text(errors="replace").splitlines()
            if "warm-up" in line or "warming" in line or "ready after" in line
        ]
    plan = watch.plan[0] if watch.plan else (0, "", math.nan)
    return StartRow(
        watch.serving_s,
        watch.ready_s,
        tuple(watch.seen),
        *plan,
        own,
        others,
        watch.exit_s,
        tuple(lines),
    )


def _report(rows: Sequence[StartRow], tree: Path) -> None:
    print(f"cold starts of {tree.name}: {len(rows)}")
    headers = [
        "run",
        "serving s",
        "ready s",
        "warming seen",
        "plan meanwhile",
        "plan s",
        "server CPU s",
        "other load (cores)",
        "exit after SIGTERM s",
    ]
    body = [
        [
            str(i + 1),
            num(row.serving_s, 1),
            num(row.ready_s, 1),
            " ".join(row.warming_seen),
            f"{row.plan_status} {row.plan_code}",
            num(row.plan_s, 2),
            num(row.server_cpu_s, 1),
            num(row.others_cores, 2),
            num(row.exit_s, 2),
        ]
        for i, row in enumerate(rows)
    ]
    print("\n".join(table(headers, body)))
    ready = [row.ready_s for row in rows if not math.isnan(row.ready_s)]
    if ready:
        print(f"\nmedian ready: {median(ready):.1f} s")
    print("\nlast run's log:\n" + "\n".join("    " + line for line in rows[-1].log))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the cold starts (or the steps) and print the table."""
    parser = argparse.ArgumentParser(prog="python -m bench.suites.cold_start", description=__doc__)
    parser.add_argument("--tree", type=Path, default=TREE, help="checkout whose service runs")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--sigterm", type=float, metavar="S", help="SIGTERM S s after the start")
    parser.add_argument("--steps", action="store_true", help="time each warm-up group alone")
    parser.add_argument("--steps-here", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.steps_here:
        compile_steps()
        return 0
    if args.steps:
        with tempfile.TemporaryDirectory(prefix="skyroute-steps-") as folder:
            command = [sys.executable, "-m", "bench.suites.cold_start", "--steps-here"]
            env = {**os.environ, "NUMBA_CACHE_DIR": folder}
            return subprocess.run(command, env=env, cwd=TREE, check=False).returncode
    tree = args.tree.resolve()
    _report([cold_start(tree, args.sigterm) for _ in range(args.runs)], tree)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
