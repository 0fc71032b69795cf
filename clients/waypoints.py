"""A point of a planned path as the client reads and writes it: ``x``, ``y``, time, height."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from clients.reading import optional_float

__all__ = ["Waypoint"]


@dataclass(frozen=True)
class Waypoint:
    """A point of the path, its arrival time ``t_s`` (seconds after departure), its height.

    The JSON member ``t`` is the attribute ``t_s`` here, and ``z`` is ``z_m`` (metres above
    the map's ground; None where the answer gives none: a flat plan), named with their units
    like every figure of the client; :meth:`from_json` and :meth:`to_json` map one to the other.

    >>> waypoint = Waypoint.from_json({"x": 3, "y": 4, "t": 1.25})
    >>> waypoint.t_s, waypoint.to_json(), Waypoint(3, 4, 1.25, 30).to_json()
    (1.25, {'x': 3.0, 'y': 4.0, 't': 1.25}, {'x': 3, 'y': 4, 't': 1.25, 'z': 30})
    """

    x: float
    y: float
    t_s: float
    z_m: float | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Waypoint:
        """Read ``{"x", "y", "t"}`` and its ``z`` if it has one."""
        return cls(
            float(data["x"]), float(data["y"]), float(data["t"]), optional_float(data.get("z"))
        )

    def to_json(self) -> dict[str, float]:
        """``{"x", "y", "t"}`` (and ``z`` when known), as the service writes and reads it."""
        data = {"x": self.x, "y": self.y, "t": self.t_s}
        if self.z_m is not None:
            data["z"] = self.z_m
        return data
