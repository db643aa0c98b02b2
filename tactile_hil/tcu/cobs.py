"""Consistent Overhead Byte Stuffing (Cheshire & Baker 1999), without the delimiters.

``encode`` output never contains 0x00, so 0x00 can delimit frames on the wire. It adds one
byte per started run of 254 non-zero bytes (one byte for every frame of this protocol).
"""

from __future__ import annotations


def encode(data: bytes | bytearray) -> bytes:
    """COBS-encode ``data`` (any bytes, zeros included); the result holds no 0x00."""
    out = bytearray()
    # Each zero-free piece becomes blocks of at most 254 bytes, each prefixed by its
    # length + 1; a block shorter than 254 stands for the zero that followed it. split()
    # does the scanning in C: a frame costs a few calls, not one per byte.
    pieces = bytes(data).split(b"\0")
    last = len(pieces) - 1
    for i, piece in enumerate(pieces):
        while len(piece) >= 254:
            out.append(0xFF)
            out += piece[:254]
            piece = piece[254:]
            if not piece and i == last:
                return bytes(out)  # a full block at the very end needs no empty one after
        out.append(len(piece) + 1)
        out += piece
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
