"""Intent acceptance as the airspace fills: the median accept with 0, 1,000 and 2,000 active.

::

    python -m bench.suites.intent_scaling                     # this tree, SQLite and Redis
    python -m bench.suites.intent_scaling --tree ../old       # another checkout (before)
    python -m bench.suites.intent_scaling --stores sqlite --counts 0,500 --accepts 20

Each (store, count) runs in a fresh process (:mod:`bench.suites.intent_accepts`) on the
tree's service: the store (a new SQLite file, or a flushed throwaway ``redis-server``) gets
``count`` active intents spread over the demo map and the next day, then ``accepts`` more are
posted one after the other through the app in-process (no network). Prints a Markdown table
of the accept's median and 90th percentile wall time, and how many were accepted (201) or
refused in conflict (409); the seeding time is beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench.common.markdown import num, table
from bench.common.redis_server import redis_available, start_redis
from bench.common.timing import median, percentile

__all__ = ["main", "measure"]

TREE = Path(__file__).resolve().parents[2]
_CHILD = Path(__file__).with_name("intent_accepts.py")


def measure(tree: Path, count: int, accepts: int, redis_url: str | None) -> dict[str, Any]:
    """One run of :mod:`bench.suites.intent_accepts` on ``tree``'s service; its results."""
    options = {"count": count, "accepts": accepts, "redis_url": redis_url}
    path = os.pathsep.join(filter(None, [str(tree), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": path, "SKYROUTE_API_KEYS": ""}
    done = subprocess.run(
        [sys.executable, "-P", str(_CHILD), json.dumps(options)],  # -P: not its folder first
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"the run failed:\n{done.stderr[-3000:]}")
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


@contextmanager
def _store_urls(stores: Sequence[str]) -> Iterator[dict[str, str | None]]:
    """Each store's URL (None: SQLite); a throwaway redis-server while the block runs."""
    if "redis" not in stores:
        yield {"sqlite": None}
        return
    why = redis_available()
    if why is not None:
        raise SystemExit(why)
    with start_redis() as url:
        yield {"sqlite": None, "redis": url}


def _flush(url: str | None) -> None:
    if url is not None:
        import redis

        redis.Redis.from_url(url).flushdb()


def _row(store: str, result: dict[str, Any]) -> list[str]:
    walls_ms = [1e3 * wall for wall in result["walls_s"]]
    statuses = result["statuses"]
    return [
        store,
        str(result["count"]),
        num(median(walls_ms), 1),
        num(percentile(walls_ms, 90), 1),
        str(statuses.count(201)),
        str(statuses.count(409)),
        str(len(statuses) - statuses.count(201) - statuses.count(409)),
        num(result["seed_s"], 1),
    ]


def main(argv: Sequence[str] | None = None) -> int:
    """Measure every (store, count) and print the table."""
    parser = argparse.ArgumentParser(
        prog="python -m bench.suites.intent_scaling", description=__doc__
    )
    parser.add_argument("--tree", type=Path, default=TREE, help="checkout whose service runs")
    parser.add_argument("--stores", default="sqlite,redis", help="comma-separated")
    parser.add_argument("--counts", default="0,1000,2000", help="active intents, comma-separated")
    parser.add_argument("--accepts", type=int, default=40, help="accepts timed per run")
    args = parser.parse_args(argv)
    stores = [name for name in args.stores.split(",") if name]
    counts = [int(count) for count in args.counts.split(",") if count]
    tree = args.tree.resolve()
    rows = []
    with _store_urls(stores) as urls:
        for store in stores:
            for count in counts:
                _flush(urls[store])
                rows.append(_row(store, measure(tree, count, args.accepts, urls[store])))
                print(" | ".join(rows[-1]), file=sys.stderr, flush=True)
    print(f"intent accepts on {tree.name}, {args.accepts} per run, one after the other\n")
    headers = [
        "store",
        "active intents",
        "accept median ms",
        "p90 ms",
        "accepted",
        "conflict",
        "other",
        "seeding s",
    ]
    print("\n".join(table(headers, rows)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
