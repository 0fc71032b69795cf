r"""Whether a README block shows what the code answers: JSON to 1e-6, text exactly, timings aside.

>>> shown = '\n```json\n{"length_m": 549.19, "planning_ms": 17.8}\n```\n'
>>> differences(shown, shown.replace("17.8", "40.1"))
[]
>>> differences(shown, shown.replace("549.19", "552.0"))
['length_m: 549.19 shown, 552.0 now']
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

__all__ = ["VOLATILE_KEYS", "differences", "json_differences", "without_volatile"]

VOLATILE_KEYS = frozenset({"planning_ms", "took_ms", "departure_at"})  # timings, the clock
_VOLATILE_TEXT = (
    re.compile(r'"took_ms":[\d.]+'),  # a stream's replan reason
    re.compile(r"\(\d+ ms\)"),  # skyroute replay's replan time
    re.compile(r"(?m)^((?:astar_apf|astar_smooth|astar|apf) .*?)\s+[\d.]+$"),  # a table's plan_ms
)
_TOLERANCE = 1e-6
_FENCE = re.compile(r"```(\w*)\n(.*?)```", flags=re.S)


def without_volatile(text: str) -> str:
    """``text`` with its timings blanked (a table row keeps everything before its plan_ms)."""
    for pattern in _VOLATILE_TEXT:
        text = pattern.sub(lambda m: m[1] + " #" if m.groups() else "#", text)
    return text


def _close(shown: float, now: float) -> bool:
    return math.isclose(shown, now, rel_tol=0.0, abs_tol=_TOLERANCE)


def json_differences(shown: Any, now: Any, where: str = "") -> list[str]:
    """Where two JSON values differ: numbers by more than 1e-6, anything else at all.

    A member named in :data:`VOLATILE_KEYS` is compared only for being there.
    """
    here = where or "the answer"
    if isinstance(shown, dict) and isinstance(now, dict):
        if list(shown) != list(now):
            return [f"{here}: members {list(shown)} shown, {list(now)} now"]
        return [
            line
            for key in shown
            if key not in VOLATILE_KEYS
            for line in json_differences(shown[key], now[key], f"{where}.{key}".lstrip("."))
        ]
    if isinstance(shown, list) and isinstance(now, list):
        if len(shown) != len(now):
            return [f"{here}: {len(shown)} items shown, {len(now)} now"]
        return [
            line
            for i, (a, b) in enumerate(zip(shown, now, strict=True))
            for line in json_differences(a, b, f"{where}[{i}]")
        ]
    numbers = (int, float)
    if isinstance(shown, numbers) and isinstance(now, numbers) and type(shown) is not bool:
        return [] if _close(shown, now) else [f"{here}: {shown} shown, {now} now"]
    return [] if shown == now else [f"{here}: {shown!r} shown, {now!r} now"]


def _parts(markdown: str) -> list[tuple[str, str]]:
    """(language, body) of each fenced block and ("prose", text) between them."""
    parts, at = [], 0
    for fence in _FENCE.finditer(markdown):
        parts.append(("prose", " ".join(markdown[at : fence.start()].split())))
        parts.append((fence[1], fence[2]))
        at = fence.end()
    parts.append(("prose", " ".join(markdown[at:].split())))
    return [(kind, body) for kind, body in parts if body or kind != "prose"]


def _text_differences(kind: str, shown: str, now: str) -> list[str]:
    shown_lines = without_volatile(shown).splitlines()
    now_lines = without_volatile(now).splitlines()
    if shown_lines == now_lines:
        return []
    first = next(
        (i for i, (a, b) in enumerate(zip(shown_lines, now_lines, strict=False)) if a != b),
        min(len(shown_lines), len(now_lines)),
    )
    was, now_line = (
        lines[first] if first < len(lines) else "" for lines in (shown_lines, now_lines)
    )
    return [f"{kind} line {first + 1}: {was!r} shown, {now_line!r} now"]


def differences(shown: str, now: str) -> list[str]:
    """What differs between a block's Markdown as shown and as made now (empty: nothing)."""
    shown_parts, now_parts = _parts(shown), _parts(now)
    if [k for k, _ in shown_parts] != [k for k, _ in now_parts]:
        return [f"blocks {[k for k, _ in shown_parts]} shown, {[k for k, _ in now_parts]} now"]
    found = []
    for (kind, a), (_, b) in zip(shown_parts, now_parts, strict=True):
        if kind == "json":
            found += json_differences(json.loads(a), json.loads(b))
        else:
            found += _text_differences(kind, a, b)
    return found
