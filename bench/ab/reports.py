"""Two benchmark reports side by side: which of their figures differ, timings apart.

``python -m bench.ab.reports BEFORE.md AFTER.md [--all]`` pairs the Markdown tables of two
reports written by ``python -m bench.run`` (of two revisions, on one machine, one after the
other) by their heading, their header row and their row label, and compares them cell by cell.
A cell is a *timing* when its column or row names a time (ms, s, CPU, latency, load, a rate,
a date or the commit), its text carries a time unit, or its table times something (speed
against a peer, the HTTP overhead, the first stream event, throughput, overload); every other
cell is a *figure* (lengths, clearances, counts, gaps, outcomes). Numbers below 1e-9 on both
sides are equal (cross-check residuals at machine precision). It prints the counts, then every
differing figure (and with ``--all`` every differing timing); the exit code is 1 when a figure
differs.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Cell", "Comparison", "compare", "main", "table_cells"]

_TIMING = re.compile(
    r"\bms\b|\bs\b|time|cpu|latency|load|/s\b|per s|date|commit|wall|p50|p90|p99|median ms",
    re.IGNORECASE,
)
_TIMED_TABLE = re.compile(r"speed|overhead|throughput|stream|overload", re.IGNORECASE)
_TIME_UNIT = re.compile(r"\d\s*(?:ms|s)\b")
_NUMBER = re.compile(r"-?\d[\d,]*\.?\d*(?:e-?\d+)?")
_TINY = 1e-9


@dataclass(frozen=True)
class Cell:
    """One table cell: where it is (heading, header row, row label, column) and its text."""

    heading: str
    header: str
    row: str
    column: str
    text: str

    @property
    def key(self) -> tuple[str, str, str, str]:
        """Where the cell is: the same in both reports for the same figure."""
        return (self.heading, self.header, self.row, self.column)

    @property
    def is_timing(self) -> bool:
        """Whether the cell holds a time (or a ratio of times) rather than a figure."""
        return bool(
            _TIMING.search(self.column)
            or _TIMING.search(self.row)
            or _TIMED_TABLE.search(self.heading)
            or _TIME_UNIT.search(self.text)
        )


@dataclass(frozen=True)
class Comparison:
    """How two reports' cells compare."""

    same: int
    figures: list[tuple[Cell, Cell]]
    timings: list[tuple[Cell, Cell]]
    unpaired: int


def table_cells(text: str) -> Iterator[Cell]:
    """Every body cell of every Markdown table in ``text`` but the row labels."""
    heading, header, seen = "", None, set()
    for line in text.splitlines():
        if line.startswith("#"):
            heading = line.lstrip("# ").strip()
            continue
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if set("".join(cells)) <= set("-: "):
            continue
        if header is None:
            header = cells
            continue
        row = _unique(heading, " / ".join(header), cells[0], seen)
        for column, text_ in zip(header[1:], cells[1:], strict=False):
            yield Cell(heading, " / ".join(header), row, column, text_)


def _unique(heading: str, header: str, label: str, seen: set[tuple[str, str, str]]) -> str:
    """The row label, numbered where a table repeats it."""
    row, n = label, 1
    while (heading, header, row) in seen:
        n += 1
        row = f"{label} #{n}"
    seen.add((heading, header, row))
    return row


def _equal(a: str, b: str) -> bool:
    if a == b:
        return True
    numbers_a, numbers_b = _NUMBER.findall(a), _NUMBER.findall(b)
    if not numbers_a or _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
        return False
    values = [float(x.replace(",", "")) for x in numbers_a + numbers_b]
    return all(abs(v) < _TINY for v in values)


def compare(before: str, after: str) -> Comparison:
    """Pair the cells of two reports and sort the differences into figures and timings."""
    cells_before = {cell.key: cell for cell in table_cells(before)}
    cells_after = {cell.key: cell for cell in table_cells(after)}
    same, figures, timings = 0, [], []
    for key, old in cells_before.items():
        new = cells_after.get(key)
        if new is None:
            continue
        if _equal(old.text, new.text):
            same += 1
        else:
            (timings if old.is_timing else figures).append((old, new))
    paired = len(cells_before.keys() & cells_after.keys())
    unpaired = len(cells_before) + len(cells_after) - 2 * paired
    return Comparison(same, figures, timings, unpaired)


def _line(old: Cell, new: Cell) -> str:
    return f"{old.heading} | {old.row} | {old.column}: {old.text} -> {new.text}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--all", action="store_true", help="list the differing timings too")
    args = parser.parse_args(argv)
    result = compare(args.before.read_text(), args.after.read_text())
    print(
        f"{result.same} cells equal, {len(result.figures)} figures differ, "
        f"{len(result.timings)} timings differ, {result.unpaired} cells in one report only"
    )
    for old, new in result.figures + (result.timings if args.all else []):
        print(_line(old, new))
    return 1 if result.figures else 0


if __name__ == "__main__":
    sys.exit(main())
