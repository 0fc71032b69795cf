r"""A change of a map's intents as bytes, alike in both stores: a JSON header, then the document.

The header (one line: JSON escapes every newline inside it) holds the kind, the time and every
field of the record but its document, which follows the newline as it is. A ``"changed"``
also keeps the record it replaced, whole, under the header's ``previous`` (its document as a
JSON string), so that a reader of the log knows where the intent was before the change
without having seen it: an entry written before that key has none (None), and a reader that
does not know the key reads the rest as ever.

>>> record = IntentRecord("a", 20.0, b'{"x":\n1}', IntentExtent(0, 0, 1, 1, 5.0), "ops", "v1")
>>> entry = encode_change(Write("created", record), at_s=4.5)
>>> decode_change(7, entry) == IntentChange(7, "created", "a", record, 4.5)
True
>>> decode_change(8, encode_change(Write("deleted", IntentRecord("b", 1.0, b"")), 2.0)).record
IntentRecord(intent_id='b', expires_at_s=1.0, document=b'', extent=None, owner=None, ovn=None)
>>> moved = IntentRecord("a", 30.0, b'{"y": 2}', None, "ops", "v2")
>>> changed = encode_change(Write("changed", moved, record), 6.0)
>>> decode_change(9, changed).previous == record
True
>>> changed.partition(b"\n")[2] == moved.document  # what a reader without ``previous`` reads
True
>>> unreadable = IntentRecord("a", 20.0, b"\xff not UTF-8", None, "ops", "v1")
>>> print(decode_change(9, encode_change(Write("changed", moved, unreadable), 6.0)).previous)
None
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, cast

from service.store.base import ChangeKind, IntentChange, IntentExtent, IntentRecord

__all__ = ["Write", "decode_change", "encode_change"]


@dataclass(frozen=True)
class Write:
    """One write of an intent, to be logged: what it did, its record, what it replaced.

    ``record`` is the record written (a deletion's: the one removed); ``previous`` the record a
    ``"changed"`` replaced (None for the others).
    """

    kind: ChangeKind
    record: IntentRecord
    previous: IntentRecord | None = None


def _fields(record: IntentRecord) -> dict[str, Any]:
    """Every field of the record but its document and id, as the header holds them."""
    box = record.extent
    return {
        "expires_at_s": record.expires_at_s,
        "extent": None
        if box is None
        else [box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s],
        "owner": record.owner,
        "ovn": record.ovn,
    }


def _record(intent_id: str, fields: dict[str, Any], document: bytes) -> IntentRecord:
    box = fields["extent"]
    return IntentRecord(
        intent_id,
        float(fields["expires_at_s"]),
        document,
        None if box is None else IntentExtent(*(float(value) for value in box)),
        fields["owner"],
        fields["ovn"],
    )


def _previous(record: IntentRecord | None) -> dict[str, Any] | None:
    """The replaced record for the header; None when there is none or its bytes are not text.

    A document that is not UTF-8 could never be read as an intent: it is not kept.
    """
    if record is None:
        return None
    try:
        text = record.document.decode("utf-8")
    except UnicodeDecodeError:
        return None
    return {**_fields(record), "document": text}


def encode_change(write: Write, at_s: float) -> bytes:
    """The bytes that :func:`decode_change` reads back."""
    record = write.record
    header: dict[str, Any] = {"kind": write.kind, "at_s": at_s, "intent_id": record.intent_id}
    header |= _fields(record)
    previous = _previous(write.previous)
    if previous is not None:
        header["previous"] = previous
    return json.dumps(header, separators=(",", ":")).encode() + b"\n" + record.document


def decode_change(seq: int, entry: bytes) -> IntentChange:
    """The ``seq``-th change from the bytes :func:`encode_change` made."""
    line, _, document = entry.partition(b"\n")
    header = json.loads(line)
    intent_id = str(header["intent_id"])
    record = _record(intent_id, header, document)
    kept = header.get("previous")
    previous = None if kept is None else _record(intent_id, kept, kept["document"].encode())
    kind = cast(ChangeKind, header["kind"])
    return IntentChange(seq, kind, intent_id, record, float(header["at_s"]), previous)
