"""The rows of ``python -m bench.suites.utm_intents``: a load run's and a race's, as tables.

The load table gives each run's rate, latencies and answers against the target (at least 200
checks/s with a p99 of at most 100 ms; beside it the p99 of the checks whose answer did not
wait for a suggestion planned in the lane, and the refusals answered while their suggestion
still planned, with how many of those were then planned), how late the load generator itself
sent (its p99: a generator starved of the cores says so there, the verdict still counts every
check), the servers' full collections in the run, and on Redis how fast the machine ran during
it (redis-server's CPU milliseconds a check: its work per command is fixed, and a shared
machine runs every process slower at times, redis-server's too). The race table gives each
store's conflicting creations at once and the audit of what was kept (nothing lost, no phantom,
no conflicting pair).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from bench.common.markdown import num, table, verdict
from bench.common.timing import median, percentile
from bench.suites.utm_audit import Audit

__all__ = [
    "TARGET_P99_MS",
    "TARGET_RATE_PER_S",
    "LoadRow",
    "RaceRow",
    "load_line",
    "load_table",
    "race_table",
]

TARGET_RATE_PER_S, TARGET_P99_MS = 200.0, 100.0


@dataclass(frozen=True)
class LoadRow:
    """One timed run of checks on one store."""

    store: str
    again_share: float
    active_before: int
    checks: int
    wall_s: float
    latencies_ms: tuple[float, ...]
    accepted: int
    refused: int
    suggested: int  # refusals that carried a suggestion
    other: str  # the other statuses and their counts, e.g. "503 x 3" (0: no answer)
    sender_late_ms: tuple[float, ...] = ()  # each check's lateness of its own sender
    full_collections: tuple[int, float] | None = None  # the servers' in the run: count, ms
    redis_cpu_ms: float | None = None  # redis-server's CPU ms a check in the run (Redis only)
    others_ms: tuple[float, ...] = ()  # the latencies of the checks not planned in the lane
    handed_out: tuple[int, int] = (0, 0)  # refusals answered before their suggestion; planned

    @property
    def rate_per_s(self) -> float:
        """Checks answered 201 or 409 per second of the run."""
        return (self.accepted + self.refused) / self.wall_s


@dataclass(frozen=True)
class RaceRow:
    """The race of conflicting creations on one store, and the audit of the airspace after it."""

    store: str
    posted: int
    accepted: int
    refused: int
    other: str  # the other statuses and their counts, e.g. "503 x 3" (0: no answer)
    audit: Audit


_LOAD_HEADERS = (
    "store | sent again | active before | checks | checks/s | p50 ms | p90 ms | p99 ms | 201"
    " | 409 | of which suggested | planned in the lane | handed out (planned later)"
    " | p99 ms of the others | other"
    " | sender late p99 ms | full collections (ms) | redis-server CPU ms a check"
    " | >= 200/s, p99 <= 100 ms"
).split(" | ")
_RACE_HEADERS = (
    "store | race posted | 201 | 409 | other | listed | lost | phantoms"
    " | conflicting pairs (checked) | target"
).split(" | ")


def load_table(rows: Sequence[LoadRow]) -> list[str]:
    """The load runs' table, one row each."""
    return table(_LOAD_HEADERS, [load_line(row) for row in rows])


def race_table(races: Sequence[RaceRow]) -> list[str]:
    """The races' table, one row per store."""
    return table(_RACE_HEADERS, [_race_line(race) for race in races])


def load_line(row: LoadRow) -> list[str]:
    """One load run as a table line, its verdict against the target last."""
    p99 = percentile(row.latencies_ms, 99)
    met = row.rate_per_s >= TARGET_RATE_PER_S and p99 <= TARGET_P99_MS
    return [
        row.store,
        f"{row.again_share:.0%}",
        str(row.active_before),
        str(row.checks),
        num(row.rate_per_s, 1),
        num(median(row.latencies_ms), 1),
        num(percentile(row.latencies_ms, 90), 1),
        num(p99, 1),
        str(row.accepted),
        str(row.refused),
        str(row.suggested),
        str(len(row.latencies_ms) - len(row.others_ms)),
        f"{row.handed_out[0]} ({row.handed_out[1]})",
        num(percentile(row.others_ms, 99), 1) if row.others_ms else "-",
        row.other,
        num(percentile(row.sender_late_ms, 99), 1) if row.sender_late_ms else "-",
        _collections(row.full_collections),
        "-" if row.redis_cpu_ms is None else num(row.redis_cpu_ms, 2),
        verdict(met),
    ]


def _collections(counted: tuple[int, float] | None) -> str:
    if counted is None:
        return "-"
    count, ms = counted
    return f"{count} ({num(ms, 0)})"


def _race_line(row: RaceRow) -> list[str]:
    a = row.audit
    met = a.lost == 0 and a.conflicting_pairs == 0 and row.accepted == 1 and a.phantoms == 0
    return [
        row.store,
        str(row.posted),
        str(row.accepted),
        str(row.refused),
        row.other,
        str(a.listed),
        str(a.lost),
        str(a.phantoms),
        f"{a.conflicting_pairs} of {a.pairs_checked}",
        verdict(met),
    ]
