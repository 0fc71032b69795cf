"""The load generator's lean HTTP client against a real server on 127.0.0.1."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from bench.common.lean_http import LeanConnection


class _Echo(BaseHTTPRequestHandler):
    """Answers a POST with its body reversed; ``/close`` also closes the connection."""

    protocol_version = "HTTP/1.1"

    def do_POST(self) -> None:  # noqa: N802 (http.server's name)
        body = self.rfile.read(int(self.headers["Content-Length"]))[::-1]
        self.send_response(201 if self.path != "/missing" else 404)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        if self.path == "/close":
            self.send_header("Connection", "close")
            self.close_connection = True
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args: object) -> None:
        pass


@pytest.fixture
def server() -> Iterator[ThreadingHTTPServer]:
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _Echo)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield httpd
    httpd.shutdown()
    httpd.server_close()


def test_posts_on_one_kept_alive_connection_read_status_and_body(server):
    conn = LeanConnection("127.0.0.1", server.server_address[1], timeout_s=5)
    try:
        big = b"x" * 300_000 + b"!"  # more than one read of the answer
        assert conn.post("/a", b'{"a": 1}') == (201, b'}1 :"a"{')
        sock = conn._socket
        assert conn.post("/a", big) == (201, big[::-1])
        assert conn.post("/missing", b"[]") == (404, b"][")
        assert conn._socket is sock  # the same connection throughout
    finally:
        conn.close()


def test_a_connection_the_server_closes_is_opened_again(server):
    conn = LeanConnection("127.0.0.1", server.server_address[1], timeout_s=5)
    try:
        assert conn.post("/close", b"ab") == (201, b"ba")
        assert conn._socket is None  # closed as the answer said
        assert conn.post("/a", b"cd") == (201, b"dc")
    finally:
        conn.close()


def test_a_server_that_is_gone_raises_oserror():
    with ThreadingHTTPServer(("127.0.0.1", 0), _Echo) as httpd:
        port = httpd.server_address[1]
    with pytest.raises(OSError):
        LeanConnection("127.0.0.1", port, timeout_s=2).post("/a", b"{}")
