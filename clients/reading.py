"""Small readers of the service's JSON that every typed answer shares.

>>> frozen({"a": 1})["a"], optional_float(None), optional_float("2.5")
(1, None, 2.5)
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

__all__ = ["frozen", "optional_float"]


def frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    """A read-only copy of a JSON object (what the frozen answers keep)."""
    return MappingProxyType(dict(mapping))


def optional_float(value: Any) -> float | None:
    """A JSON number as a float, or None where the answer gives none."""
    return None if value is None else float(value)
