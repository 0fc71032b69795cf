"""A lean HTTP/1.1 client for load generators: one kept-alive connection, POSTs, little parsing.

A load generator runs on the same cores as the servers it measures, so what it spends per
request is taken from them. :class:`http.client.HTTPConnection` builds each request header by
header and parses every answer's headers with :mod:`email`; this client writes a request as
one prepared byte string and reads only the status line, ``Content-Length`` and
``Connection`` of the answer (the servers it talks to always send a length).

Any failure (a reset, a close, an answer it cannot read) raises :class:`OSError`; the caller
opens a new connection.
"""

from __future__ import annotations

import socket

__all__ = ["LeanConnection"]

_HEAD_END = b"\r\n\r\n"
_MAX_HEAD = 64 * 1024


class LeanConnection:
    """A kept-alive connection to ``host:port`` that POSTs JSON bodies."""

    def __init__(self, host: str, port: int, timeout_s: float) -> None:
        self._address = (host, port)
        self._timeout_s = timeout_s
        self._socket: socket.socket | None = None
        self._buffer = b""

    def _connected(self) -> socket.socket:
        if self._socket is None:
            sock = socket.create_connection(self._address, self._timeout_s)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._socket, self._buffer = sock, b""
        return self._socket

    def post(self, path: str, body: bytes) -> tuple[int, bytes]:
        """POST ``body`` (JSON) to ``path``: the answer's status and body."""
        sock = self._connected()
        head = (
            f"POST {path} HTTP/1.1\r\nHost: {self._address[0]}:{self._address[1]}\r\n"
            f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n"
        )
        sock.sendall(head.encode("ascii") + body)
        status, length, closes = self._head(sock)
        content = self._take(sock, length)
        if closes:
            self.close()
        return status, content

    def _head(self, sock: socket.socket) -> tuple[int, int, bool]:
        """The answer's status, Content-Length and whether the server closes the connection."""
        while (end := self._buffer.find(_HEAD_END)) < 0:
            if len(self._buffer) > _MAX_HEAD:
                raise OSError("an answer's head is too long")
            self._fill(sock)
        head, self._buffer = self._buffer[:end], self._buffer[end + len(_HEAD_END) :]
        lines = head.decode("latin-1").split("\r\n")
        status = int(lines[0].split(" ", 2)[1])
        fields = {}
        for line in lines[1:]:
            name, _, value = line.partition(":")
            fields[name.strip().lower()] = value.strip().lower()
        if "content-length" not in fields:
            raise OSError("an answer without Content-Length")
        return status, int(fields["content-length"]), fields.get("connection") == "close"

    def _take(self, sock: socket.socket, length: int) -> bytes:
        while len(self._buffer) < length:
            self._fill(sock)
        content, self._buffer = self._buffer[:length], self._buffer[length:]
        return content

    def _fill(self, sock: socket.socket) -> None:
        chunk = sock.recv(256 * 1024)
        if not chunk:
            raise OSError("the server closed the connection")
        self._buffer += chunk

    def close(self) -> None:
        """Close the connection (the next post opens a new one)."""
        if self._socket is not None:
            self._socket.close()
        self._socket, self._buffer = None, b""
