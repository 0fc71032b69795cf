"""A log filter that masks API keys in what uvicorn logs, before any handler writes a line.

uvicorn logs each request's target with its query string: HTTP requests in the access log
(``uvicorn.access``), a WebSocket handshake in ``uvicorn.error``
(``"WebSocket /v1/replan/ws?api_key=..." [accepted]``), where a browser's only way to send a
key is the query; at debug level the websockets library also logs every handshake header
through ``uvicorn.error`` (``< x-api-key: ...``, ``< sec-websocket-protocol: ..., key....``).
:func:`install_redaction` puts :class:`SecretRedactor` on both loggers (once per process, by
:func:`service.main.create_app`, whichever way uvicorn was started): the value of every
``api_key`` query parameter (its name percent-decoded, as the route reads it), of the
``X-API-Key`` and ``Authorization`` headers and of a ``key.`` subprotocol becomes ``***``.
A record keeps its arguments (uvicorn's access formatter reads them), only their text changes.

>>> redact("/v1/replan/ws?other=1&api%5Fkey=s3cret&api_keys=kept")
'/v1/replan/ws?other=1&api%5Fkey=***&api_keys=kept'
>>> record = logging.LogRecord("uvicorn.error", 10, "", 0, "< %s: %s", ("X-API-Key", "k"), None)
>>> SecretRedactor().filter(record), record.getMessage()
(True, '< X-API-Key: ***')
"""

from __future__ import annotations

import logging
import re
from urllib.parse import unquote_plus

__all__ = ["MASK", "SecretRedactor", "install_redaction", "redact"]

MASK = "***"
REDACTED_LOGGERS = ("uvicorn.access", "uvicorn.error")
_QUERY_PAIR = re.compile(r"(?P<lead>[?&])(?P<name>[^=&#\s\"]*)=(?P<value>[^&#\s\"]*)")
_KEY_PROTOCOL = re.compile(r"(?<![\w.-])key\.[^,\s]+")
_KEY_PARAMETER = "api_key"
_KEY_HEADERS = frozenset({"x-api-key", "authorization", "proxy-authorization"})
_PROTOCOL_HEADER = "sec-websocket-protocol"


def _mask_pair(match: re.Match[str]) -> str:
    if unquote_plus(match["name"]).strip().lower() != _KEY_PARAMETER:
        return match[0]
    return f"{match['lead']}{match['name']}={MASK}"


def redact(text: str) -> str:
    """``text`` with the value of every ``api_key`` query parameter masked."""
    return _QUERY_PAIR.sub(_mask_pair, text)


def _header_value(name: object, value: str) -> str:
    """A header's value as it may be logged, given the argument before it (its name)."""
    header = name.strip().lower() if isinstance(name, str) else ""
    if header in _KEY_HEADERS:
        return MASK
    if header == _PROTOCOL_HEADER:
        return _KEY_PROTOCOL.sub(f"key.{MASK}", value)
    return redact(value)


class SecretRedactor(logging.Filter):
    """Masks API keys in a record's message and string arguments; never drops a record."""

    def filter(self, record: logging.LogRecord) -> bool:
        """Rewrite the record in place; always True."""
        if isinstance(record.msg, str):
            record.msg = redact(record.msg)
        if isinstance(record.args, tuple):
            args = record.args
            record.args = tuple(
                _header_value(args[index - 1] if index else None, arg)
                if isinstance(arg, str)
                else arg
                for index, arg in enumerate(args)
            )
        return True


_REDACTOR = SecretRedactor()  # stateless: one instance, so installing twice adds it once


def install_redaction() -> None:
    """Put the redacting filter on uvicorn's access and error loggers (idempotent)."""
    for name in REDACTED_LOGGERS:
        logging.getLogger(name).addFilter(_REDACTOR)
