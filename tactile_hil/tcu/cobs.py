"""Consistent Overhead Byte Stuffing (Cheshire & Baker 1999), without the delimiters.

``encode`` output never contains 0x00, so 0x00 can delimit frames on the wire. It adds one
byte per started run of 254 non-zero bytes (one byte for every frame of this protocol).
"""

from __future__ import annotations


def encode(data: bytes | bytearray) -> bytes:
    """COBS-encode ``data`` (any bytes, zeros included); the result holds no 0x00."""
    out = bytearray()
    start = 0
    n = len(data)
    while True:
        # A block is up to 254 non-zero bytes, prefixed by its length + 1.
        zero = data.find(0, start, min(n, start + 254))
        if zero < 0:
            end = min(n, start + 254)
            out.append(end - start + 1)
            out += data[start:end]
            if end == n:
                # A full 254-byte block at the very end needs no trailing empty block.
                return bytes(out)
            start = end
        else:
            out.append(zero - start + 1)
            out += data[start:zero]
            start = zero + 1
            if start == n:
                out.append(1)  # the data ended in a zero: an empty final block stands for it
                return bytes(out)


def decode(run: bytes | bytearray | memoryview) -> bytes | None:
    """Decode one COBS run (the bytes between two 0x00).

    Returns None when ``run`` is not a valid encoding (a zero byte inside, or a block length
    that points past the end), which happens with garbage or lost bytes. Never raises.
    """
    out = bytearray()
    i = 0
    n = len(run)
    while i < n:
        code = run[i]
        end = i + code
        if code == 0 or end > n:
            return None
        block = run[i + 1 : end]
        if 0 in block:
            return None
        out += block
        i = end
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)
