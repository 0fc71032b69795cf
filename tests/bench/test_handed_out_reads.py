"""The intents bench reads the suggestions handed out later, against a server on 127.0.0.1."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from bench.common.service_process import Server
from bench.suites.utm_load import Check, handed_out_states


class _Kept(BaseHTTPRequestHandler):
    """``/slow``: 202 planning twice, then planned; ``/failed``: failed; else 404."""

    protocol_version = "HTTP/1.1"
    reads = 0

    def do_GET(self) -> None:  # noqa: N802 (http.server's name)
        if self.path == "/slow":
            type(self).reads += 1
            planned = {"planning_ms": 812.0}
            kept = {"state": "planning"} if self.reads <= 2 else {"state": "planned"}
            status = 202 if self.reads <= 2 else 200
            kept["suggestion"] = planned if status == 200 else None
        elif self.path == "/failed":
            status, kept = 200, {"state": "failed", "suggestion": None}
        else:
            status, kept = 404, {"code": "unknown_suggestion"}
        body = json.dumps(kept).encode()
        self.send_response(status)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args: object) -> None:
        pass


@pytest.fixture
def server() -> Iterator[Server]:
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _Kept)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield Server("127.0.0.1", httpd.server_address[1], 1)
    httpd.shutdown()


def _check(url: str | None) -> Check:
    return Check(0, "again", 0, 409, None, 0.01, 0.0, handed_out=url)


def test_each_suggestion_handed_out_is_read_until_it_no_longer_plans(server):
    checks = [_check("/slow"), _check(None), _check("/failed"), _check("/gone")]
    assert handed_out_states([server], checks) == [
        ("planned", 812.0),
        ("failed", None),
        ("404", None),
    ]
