"""A plan in an export format, as the service sent it: its bytes, media type, and a way to save it.

>>> export = Export("geojson", "application/geo+json", b'{"type": "FeatureCollection"}')
>>> export.json()["type"], export.text[:1]
('FeatureCollection', '{')
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["Export"]


@dataclass(frozen=True)
class Export:
    """A plan in an export format: ``geojson``, ``qgc_plan`` (a .plan file) or ``wpl``."""

    format: str
    media_type: str
    content: bytes

    @property
    def text(self) -> str:
        """The content as text (every format is UTF-8 text)."""
        return self.content.decode()

    def json(self) -> Any:
        """The content parsed as JSON (``geojson`` and ``qgc_plan``)."""
        return json.loads(self.content)

    def save(self, path: str | Path) -> Path:
        """Write the content to ``path`` and return it."""
        target = Path(path)
        target.write_bytes(self.content)
        return target
