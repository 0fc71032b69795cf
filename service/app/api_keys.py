"""API keys as named tenants: parsed from ``SKYROUTE_API_KEYS``, matched in constant time.

Each entry is ``name:key`` or a bare ``key``; a bare key is named after its place in the list
(``key-1``, ``key-2``, ...), never after the key itself. The name is the tenant: it owns the
airspace intents its key creates, and it is what logs and metrics show. Names are 1-64
letters, digits, ``.``, ``_`` or ``-`` (first a letter or digit), and the text before the
first ``:`` of an entry is always its name, so a key that holds a ``:`` must be given a name.
With no keys authentication is off and every request is the tenant :data:`ANONYMOUS`.

>>> [(k.name, k.key.get_secret_value()) for k in parse_keys("ops:k1, k2")]
[('ops', 'k1'), ('key-2', 'k2')]
>>> tenant_of(parse_keys("ops:k1, k2"), "k2"), tenant_of((), None)
('key-2', 'anonymous')
"""

from __future__ import annotations

import hmac
import re
from collections.abc import Iterable, Sequence

from pydantic import BaseModel, ConfigDict, SecretStr

from service.problems.errors import UnauthorizedError

__all__ = ["ANONYMOUS", "NamedKey", "parse_keys", "tenant_of"]

ANONYMOUS = "anonymous"
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")


class NamedKey(BaseModel):
    """One accepted API key and the tenant name it stands for."""

    model_config = ConfigDict(frozen=True)

    name: str
    key: SecretStr


def _entry(text: str, position: int) -> NamedKey:
    """One entry of the list (``position`` counts from 1); errors never quote the key."""
    name, colon, key = text.partition(":")
    if not colon:
        name, key = f"key-{position}", text
    name, key = name.strip(), key.strip()
    if not _NAME.fullmatch(name):
        raise ValueError(
            f"entry {position}: a name is 1-64 letters, digits, '.', '_' or '-' before the ':'"
        )
    if not key:
        raise ValueError(f"entry {position} ({name}) has no key after the ':'")
    return NamedKey(name=name, key=SecretStr(key))


def parse_keys(value: str | Iterable[str | NamedKey]) -> tuple[NamedKey, ...]:
    """The named keys of a comma-separated list (or of a sequence of entries).

    Raises ``ValueError`` (naming entries by position, never quoting a key) for a malformed
    entry, a name given twice, or a key given twice.
    """
    items = value.split(",") if isinstance(value, str) else list(value)
    texts = [item for item in items if not isinstance(item, str) or item.strip()]
    keys = [
        item if isinstance(item, NamedKey) else _entry(item.strip(), position)
        for position, item in enumerate(texts, start=1)
    ]
    names = [k.name for k in keys]
    secrets = [k.key.get_secret_value() for k in keys]
    for index in range(len(keys)):
        if names[index] in names[:index]:
            first = names.index(names[index]) + 1
            raise ValueError(f"entries {first} and {index + 1} are both named {names[index]!r}")
        if secrets[index] in secrets[:index]:
            first = secrets.index(secrets[index]) + 1
            raise ValueError(f"entries {first} and {index + 1} have the same key")
    return tuple(keys)


def tenant_of(keys: Sequence[NamedKey], given: str | None) -> str:
    """The tenant of an offered key, :data:`ANONYMOUS` with no keys, else Unauthorized.

    Compared in constant time against every key (no early exit on a match).
    """
    if not keys:
        return ANONYMOUS
    if given is None:
        raise UnauthorizedError("an API key is required (X-API-Key header or Bearer token)")
    offered = given.encode()
    found: str | None = None
    for entry in keys:
        if hmac.compare_digest(offered, entry.key.get_secret_value().encode()):
            found = entry.name
    if found is None:
        raise UnauthorizedError("the API key is not valid")
    return found
