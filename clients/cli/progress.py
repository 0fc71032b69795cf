r"""A progress bar on standard error for long work (batches, replays); quiet when not wanted.

>>> import io
>>> out = io.StringIO()
>>> bar = ProgressBar(4, "pairs", stream=out, enabled=True, width=8)
>>> bar.advance(2); bar.advance(2); bar.close()
>>> out.getvalue().rsplit("\r", 1)[-1]
'[########] 4/4 pairs\x1b[K\n'
"""

from __future__ import annotations

import sys
from typing import TextIO

__all__ = ["ProgressBar"]


class ProgressBar:
    """``[####....] done/total unit`` redrawn in place; enabled by default only on a terminal."""

    def __init__(
        self,
        total: int,
        unit: str,
        *,
        stream: TextIO | None = None,
        enabled: bool | None = None,
        width: int = 30,
    ) -> None:
        self.total, self.unit, self.width, self.done = max(total, 1), unit, width, 0
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.note = ""

    def advance(self, steps: int = 1, note: str = "") -> None:
        """Count ``steps`` more done and redraw (with an optional short note)."""
        self.done = min(self.total, self.done + steps)
        self.note = note
        self._draw()

    def _draw(self) -> None:
        if not self.enabled:
            return
        filled = round(self.width * self.done / self.total)
        bar = "#" * filled + "." * (self.width - filled)
        note = f"  {self.note}" if self.note else ""
        self.stream.write(f"\r[{bar}] {self.done}/{self.total} {self.unit}{note}\x1b[K")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
