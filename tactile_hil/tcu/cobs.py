"""Consistent Overhead Byte Stuffing (Cheshire & Baker 1999), without the delimiters.

``encode`` output never contains 0x00, so 0x00 can delimit frames on the wire. It adds one
byte per started run of 254 non-zero bytes (one byte for every frame of this protocol).

Both directions sit on the hot path of every frame, so each does its per-byte work in C
(split, map, ``in``, bytearray): a frame costs a few calls and a small step per block
that holds data (encode) or per code byte (decode), not a Python step per byte.
"""

from __future__ import annotations

from itertools import compress

BLOCK = 254  # most data bytes one block holds; its code byte is then 0xFF
_CODE = bytes(range(1, BLOCK + 2)) + b"\0"  # translates a block's length to its code byte


def _blocks(pieces: list[bytes]) -> list[bytes]:
    """``pieces`` (the zero-free runs between zeros) cut into blocks of at most BLOCK
    bytes; a full block stands for no zero, so a piece of k full blocks gets one more
    (maybe empty) for its zero, except at the very end of the data."""
    out: list[bytes] = []
    for piece in pieces:
        out += [piece[i : i + BLOCK] for i in range(0, len(piece) + 1, BLOCK)]
    last = pieces[-1]
    if last and len(last) % BLOCK == 0:
        out.pop()  # a full block at the very end needs no empty one after
    return out


def encode(data: bytes | bytearray) -> bytes:
    """COBS-encode ``data`` (any bytes, zeros included); the result holds no 0x00.

    Each zero-free piece becomes a block prefixed by its length + 1, which stands for the
    zero that followed it (only data of BLOCK bytes or more can hold a piece that must be
    cut into full blocks). The code bytes are made in one go; then only the non-empty
    blocks are put in after theirs (a frame's zeros come in runs: few such blocks).
    """
    blocks = bytes(data).split(b"\0")
    if len(data) >= BLOCK:
        blocks = _blocks(blocks)
    out = bytearray(bytes(map(len, blocks)).translate(_CODE))
    shift = 1  # block k goes at k + shift: after its code byte and the blocks put in so far
    for k in compress(range(len(blocks)), blocks):
        block = blocks[k]
        out[k + shift : k + shift] = block
        shift += len(block)
    return bytes(out)


def decode(run: bytes | bytearray | memoryview) -> bytes | None:
    """Decode one COBS run (the bytes between two 0x00).

    Returns None when ``run`` is not a valid encoding (a zero byte inside, or a block length
    that points past the end), which happens with garbage or lost bytes. Never raises.

    Every code byte but the first stands for a zero in the data, unless the block before
    it was full (code 0xFF): the walk visits only the code bytes.
    """
    out = bytearray(run)
    n = len(out)
    if not n:
        return b""
    if 0 in out:
        return None
    cut: list[int] = []  # code bytes after a full block: they stand for nothing
    i = 0
    code = out[0]
    while True:
        full = code == 0xFF
        i += code
        if i >= n:
            break
        code = out[i]
        if full:
            cut.append(i)
        else:
            out[i] = 0
    if i > n:
        return None
    for at in reversed(cut):
        del out[at]
    del out[0]
    return bytes(out)
