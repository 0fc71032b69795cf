"""Markdown pieces shared by the report modules: numbers, percentages, tables and verdicts.

>>> num(1.23456), num(float("nan")), pct(0.1234), verdict(False)
('1.23', 'n/a', '12.3 %', '**missed**')
>>> table(["a", "b"], [["x", "1"]])
['| a | b |', '|---|---:|', '| x | 1 |', '']
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["num", "pct", "table", "verdict"]


def num(value: float, digits: int = 2) -> str:
    """A number with ``digits`` decimals; ``n/a`` for NaN or None, ``inf`` for infinity."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return f"{value:.{digits}f}"


def pct(value: float, digits: int = 1) -> str:
    """A share (0 to 1) as a percentage; ``n/a`` for NaN."""
    return "n/a" if math.isnan(value) else f"{100 * value:.{digits}f} %"


def table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A Markdown table (first column left-aligned, the rest right), then a blank line."""
    lines = ["| " + " | ".join(headers) + " |"]
    lines.append("|" + "|".join("---" if i == 0 else "---:" for i in range(len(headers))) + "|")
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines + [""]


def verdict(met: bool | None) -> str:
    """``met``, ``**missed**`` or ``n/a`` (not measured)."""
    return "n/a" if met is None else ("met" if met else "**missed**")
