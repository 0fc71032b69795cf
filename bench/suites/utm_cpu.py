"""Where the CPU of an intent check goes, process by process: the servers, redis-server, the load.

::

    python -m bench.suites.utm_cpu --store redis --checks 1000 --rate 200
    python -m bench.suites.utm_cpu --store redis --tree ../old   # a checkout of another revision

The replicas, seeding and checks of :mod:`bench.suites.utm_intents` (1,000 seeded clear of
each other, then ``--checks`` new flights, ``--share`` of them a seed sent again, offered at
``--rate``, 0: back to back). Around the timed checks it reads each process's CPU seconds
(``/proc``, Linux; a server's workers included) and, on Redis, the server's command counts, and
prints per check: the milliseconds of CPU of each server, of redis-server and of this load
generator, and the script calls (EVALSHA, and EVAL) and transactions (EXEC) an accept cost.
``--tree`` serves another checkout's code on the same load: two revisions side by side.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import redis

from bench.common.service_process import register_everywhere
from bench.common.timing import percentile
from bench.suites.utm_flights import hamburg_airspace
from bench.suites.utm_intents import DATASET, Options, load_plan, replicas, seed_airspace
from bench.suites.utm_load import send_load

__all__ = ["main"]

_TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


def _cpu_s(pid: int) -> float:
    """The CPU seconds (user and system) of a process and its children so far."""
    children = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    total = 0.0
    for one in [pid, *map(int, children.split())]:
        try:
            fields = Path(f"/proc/{one}/stat").read_text().rsplit(")", 1)[1].split()
        except FileNotFoundError:
            continue
        total += (int(fields[11]) + int(fields[12])) * _TICK_S
    return total


def _calls(url: str | None) -> dict[str, int]:
    if url is None:
        return {}
    with redis.Redis.from_url(url) as client:
        stats = client.info("commandstats")
    return {
        name: int(stats.get(f"cmdstat_{name}", {}).get("calls", 0))
        for name in ("eval", "evalsha", "exec")
    }


def _redis_pid(url: str) -> int:
    with redis.Redis.from_url(url) as client:
        return int(client.info("server")["process_id"])


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.suites.utm_cpu", description=__doc__)
    parser.add_argument("--store", default="redis", choices=("redis", "sqlite"))
    parser.add_argument("--checks", type=int, default=1000)
    parser.add_argument("--rate", type=float, default=200.0, help="offered per s (0: back to back)")
    parser.add_argument("--share", type=float, default=0.0, help="share sent again (409)")
    parser.add_argument("--tree", type=Path, default=None, help="serve this checkout's code")
    a = parser.parse_args(argv)
    o = Options(1000, a.checks, a.rate, 16, (a.share,), 6 * 3600.0, 0, 20)
    sky, raw = hamburg_airspace(DATASET)
    rng = np.random.default_rng(o.seed)
    with replicas(a.store, a.tree) as (servers, url):
        map_id = ""
        for server in servers:
            map_id = register_everywhere(server, {**raw, "only_buildings": True})["map_id"]
        seeded, _ = seed_airspace(servers, map_id, sky, time.time() + 7200.0, o, rng)
        plan = load_plan(seeded, sky, time.time() + 7200.0, o, rng, a.share)
        pids = [s.pid for s in servers] + ([_redis_pid(url)] if url else [])
        before, calls, own = [_cpu_s(p) for p in pids], _calls(url), time.process_time()
        checks, wall = send_load(servers, map_id, plan)
        spent = [(_cpu_s(p) - b) * 1e3 / a.checks for p, b in zip(pids, before, strict=True)]
        loadgen_ms = (time.process_time() - own) * 1e3 / a.checks
        after = _calls(url)
    latencies = [c.latency_s * 1e3 for c in checks]
    print(f"{a.store}, {a.checks} checks at {a.rate or 'back to back'}/s, share {a.share}:")
    p50, p99 = percentile(latencies, 50), percentile(latencies, 99)
    print(f"  {a.checks / wall:.1f} checks/s, p50 {p50:.0f} ms, p99 {p99:.0f} ms")
    servers_ms = ", ".join(f"{ms:.2f}" for ms in spent[: len(servers)])
    print(f"  CPU ms a check: servers {servers_ms}; load generator {loadgen_ms:.2f}", end="")
    print(f"; redis-server {spent[-1]:.2f}" if url else "")
    if url:
        per = {name: (after[name] - calls[name]) / a.checks for name in after}
        scripts = per["eval"] + per["evalsha"]  # the scripts go by SHA1, EVAL after NOSCRIPT only
        print(f"  a check: {scripts:.2f} script calls, {per['exec']:.2f} transactions")


if __name__ == "__main__":
    main()
