"""std_msgs/Float64MultiArray in CDR (the bytes ROS 2 sends), written and read without building message objects.

rclpy converts every message between Python objects and C structures, which costs more than everything else a
node of this graph does in a step. The nodes publish these bytes directly and read incoming ones the same way;
on the wire they are ordinary Float64MultiArray messages (checked byte for byte against rclpy's serializer).
"""
from __future__ import annotations

import struct
from functools import lru_cache

_HEADER = b"\x00\x01\x00\x00"   # CDR, little endian

class CdrError(ValueError):
    """Bytes that are not a well-formed Float64MultiArray."""


@lru_cache(maxsize=None)
def _prefix(label: str, size: int) -> tuple[bytes, int]:
    """Everything before the data for a one-dimension layout, and the padding before the first double."""
    text = label.encode() + b"\x00"
    body = struct.pack("<II", 1, len(text)) + text
    body += b"\x00" * (-len(body) % 4)
    body += struct.pack("<III", size, size, 0)            # size, stride, data_offset
    body += struct.pack("<I", size)                        # number of doubles
    return _HEADER + body, -len(body) % 8


@lru_cache(maxsize=None)
def _layout(label: str, size: int) -> tuple[bytes, bytes, struct.Struct]:
    """What a message of a layout begins with, that with the padding before its doubles, and their format."""
    prefix, pad = _prefix(label, size)
    return prefix, prefix + b"\x00" * pad, struct.Struct(f"<{size}d")


def encode(label: str, data) -> bytes:
    """A Float64MultiArray with one dimension labelled ``label`` holding ``data`` (numbers)."""
    _, head, doubles = _layout(label, len(data))
    return head + doubles.pack(*data)


def decode_as(raw: bytes, label: str, size: int) -> tuple[float, ...]:
    """decode(raw), at once for the bytes that ``encode(label, size doubles)`` writes (every message of a topic
    begins with the same bytes: only the doubles are read); any other message as ``decode`` reads it."""
    prefix, head, doubles = _layout(label, size)
    if len(raw) == len(head) + doubles.size and raw.startswith(prefix):
        return doubles.unpack_from(raw, len(head))
    return decode(raw)


def encode_clock(seconds: float) -> bytes:
    """A rosgraph_msgs/Clock at ``seconds`` (whole nanoseconds)."""
    ns = round(seconds * 1e9)
    return _HEADER + struct.pack("<iI", ns // 1_000_000_000, ns % 1_000_000_000)


def decode_stamp(raw: bytes, at: int = 4) -> int:
    """The header stamp in ns of a stamped message's little-endian CDR bytes, the stamp at byte ``at`` (4, right
    after the encapsulation, for a message that begins with its header; 8 for a MarkerArray's first marker);
    CdrError if the bytes are too short or not little-endian CDR."""
    if len(raw) < at + 8 or raw[:2] != b"\x00\x01":
        raise CdrError("not a little-endian CDR message with a header stamp")
    sec, nsec = struct.unpack_from("<iI", raw, at)
    return sec * 1_000_000_000 + nsec


def decode_clock(raw: bytes) -> int:
    """The time of a rosgraph_msgs/Clock in ns; CdrError if the bytes are malformed."""
    if len(raw) < 12 or raw[:2] != b"\x00\x01":
        raise CdrError("not a little-endian CDR Clock")
    sec, nsec = struct.unpack_from("<iI", raw, 4)
    return sec * 1_000_000_000 + nsec


def decode(raw: bytes) -> tuple[float, ...]:
    """The data of any Float64MultiArray (any layout); CdrError if the bytes are malformed."""
    try:
        if raw[:2] != b"\x00\x01":
            raise CdrError("not little-endian CDR")
        off = 4
        (ndim,) = struct.unpack_from("<I", raw, off)
        off += 4
        if ndim > 16:
            raise CdrError(f"{ndim} layout dimensions")
        for _ in range(ndim):                              # label, size, stride
            (n,) = struct.unpack_from("<I", raw, off)
            off = off + 4 + n
            off += -(off - 4) % 4
            off += 8
        off += 4                                           # data_offset
        (count,) = struct.unpack_from("<I", raw, off)
        if count == 0:
            return ()                                      # (no alignment padding follows an empty sequence)
        off += 4
        off += -(off - 4) % 8
        if off + 8 * count > len(raw):
            raise CdrError(f"{count} doubles announced, {max(0, len(raw) - off) // 8} present")
        return struct.unpack_from(f"<{count}d", raw, off)
    except struct.error as err:
        raise CdrError(f"truncated message: {err}") from None
