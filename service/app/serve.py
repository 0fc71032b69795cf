"""``skyroute serve``: run the service with uvicorn (the demo map included)."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence

import uvicorn

__all__ = ["main"]

# The app drains before uvicorn hears of a SIGTERM (service.app.lifecycle: shutdown_grace_s
# and a second at most); this bounds uvicorn's wait for answers still being written after it.
_AFTER_DRAIN_S = 2


def main(argv: Sequence[str] | None = None) -> int:
    """Serve on ``--host``/``--port`` (or ``PORT``) with ``--workers`` (or ``WEB_CONCURRENCY``)."""
    parser = argparse.ArgumentParser(prog="skyroute serve", description=__doc__)
    parser.add_argument("--host", default=os.environ.get("HOST", "127.0.0.1"), help="bind address")
    parser.add_argument("--port", type=int, default=int(os.environ.get("PORT", "8000")))
    parser.add_argument(
        "--workers", type=int, default=int(os.environ.get("WEB_CONCURRENCY", "1")), help="processes"
    )
    args = parser.parse_args(argv)
    uvicorn.run(
        "service.main:create_app",
        factory=True,
        host=args.host,
        port=args.port,
        workers=args.workers,
        timeout_graceful_shutdown=_AFTER_DRAIN_S,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
