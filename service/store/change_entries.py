r"""A change of a map's intents as bytes, alike in both stores: a JSON header, then the document.

The header (one line: JSON escapes every newline inside it) holds the kind, the time and every
field of the record but its document, which follows the newline as it is.

>>> record = IntentRecord("a", 20.0, b'{"x":\n1}', IntentExtent(0, 0, 1, 1, 5.0), "ops", "v1")
>>> entry = encode_change("created", record, at_s=4.5)
>>> decode_change(7, entry) == IntentChange(7, "created", "a", record, 4.5)
True
>>> decode_change(8, encode_change("deleted", IntentRecord("b", 1.0, b""), 2.0)).record
IntentRecord(intent_id='b', expires_at_s=1.0, document=b'', extent=None, owner=None, ovn=None)
"""

from __future__ import annotations

import json
from typing import cast

from service.store.base import ChangeKind, IntentChange, IntentExtent, IntentRecord

__all__ = ["decode_change", "encode_change"]


def encode_change(kind: ChangeKind, record: IntentRecord, at_s: float) -> bytes:
    """The bytes that :func:`decode_change` reads back."""
    box = record.extent
    header = {
        "kind": kind,
        "at_s": at_s,
        "intent_id": record.intent_id,
        "expires_at_s": record.expires_at_s,
        "extent": None
        if box is None
        else [box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s],
        "owner": record.owner,
        "ovn": record.ovn,
    }
    return json.dumps(header, separators=(",", ":")).encode() + b"\n" + record.document


def decode_change(seq: int, entry: bytes) -> IntentChange:
    """The ``seq``-th change from the bytes :func:`encode_change` made."""
    line, _, document = entry.partition(b"\n")
    header = json.loads(line)
    box = header["extent"]
    record = IntentRecord(
        str(header["intent_id"]),
        float(header["expires_at_s"]),
        document,
        None if box is None else IntentExtent(*(float(value) for value in box)),
        header["owner"],
        header["ovn"],
    )
    kind = cast(ChangeKind, header["kind"])
    return IntentChange(seq, kind, record.intent_id, record, float(header["at_s"]))
