"""Python's cyclic collector as the service runs it: full collections rarer, every pause timed.

A replica keeps the airspace it has read (decoded intents, some 46 tracked objects each), and
a full (generation 2) collection scans every long-lived tracked object that start-up did not
freeze: tens to hundreds of milliseconds with 1,000 or more intents kept on a busy 2-core
machine (BENCHMARKS.md section 16), a pause of every request the process is serving. CPython
runs one after ``threshold2`` (10) generation-1 collections, once the objects promoted since
the last are a quarter of those it scanned. The ``gc_full_collection_every`` setting raises
``threshold2``: full collections come that many generation-1 collections apart (every cycle
is still reclaimed, later); the young generations keep CPython's thresholds.
:class:`CollectorPauses` counts and times every collection, by generation, for ``/metrics``.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Iterator

from prometheus_client.metrics_core import CounterMetricFamily, GaugeMetricFamily, Metric
from prometheus_client.registry import Collector

__all__ = ["CollectorPauses", "collector_thresholds"]

_GENERATIONS = (0, 1, 2)


def collector_thresholds(full_every: int) -> tuple[int, int, int]:
    """CPython's thresholds with full collections ``full_every`` generation-1 ones apart."""
    young, middle, _ = gc.get_threshold()
    return young, middle, full_every


class CollectorPauses(Collector):
    """Counts and times the process's collections (a ``gc.callbacks`` hook while started).

    The hook only adds numbers: it may run in any thread, inside any allocation.
    """

    def __init__(self) -> None:
        self._began = [0.0, 0.0, 0.0]
        self.counts = [0, 0, 0]
        self.seconds = [0.0, 0.0, 0.0]
        self.longest_s = [0.0, 0.0, 0.0]

    def _hook(self, phase: str, info: dict[str, int]) -> None:
        generation = info["generation"]
        if phase == "start":
            self._began[generation] = time.perf_counter()
            return
        pause = time.perf_counter() - self._began[generation]
        self.counts[generation] += 1
        self.seconds[generation] += pause
        self.longest_s[generation] = max(self.longest_s[generation], pause)

    def start(self) -> None:
        """Time every collection from now on."""
        if self._hook not in gc.callbacks:
            gc.callbacks.append(self._hook)

    def stop(self) -> None:
        """Stop timing (the app's shutdown)."""
        if self._hook in gc.callbacks:
            gc.callbacks.remove(self._hook)

    def collect(self) -> Iterator[Metric]:
        """The three families, one sample per generation."""
        counts = CounterMetricFamily(
            "skyroute_gc_collections", "Cyclic collections, by generation.", labels=["generation"]
        )
        seconds = CounterMetricFamily(
            "skyroute_gc_pause_seconds",
            "Time spent in cyclic collections (the process's pauses), by generation.",
            labels=["generation"],
        )
        longest = GaugeMetricFamily(
            "skyroute_gc_longest_pause_seconds",
            "The longest cyclic collection since start-up, by generation.",
            labels=["generation"],
        )
        for generation in _GENERATIONS:
            label = [str(generation)]
            counts.add_metric(label, self.counts[generation])
            seconds.add_metric(label, self.seconds[generation])
            longest.add_metric(label, self.longest_s[generation])
        yield from (counts, seconds, longest)
