"""CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, not reflected, no final xor.

Check value 0x29B1 for b"123456789" (docs/protocol.md §1). The standard library's
``binascii.crc_hqx`` is exactly this polynomial, unreflected, with the initial value as
its argument, in C: a frame costs well under a microsecond (the table loop in Python
took about 10 µs, on the hot path of every frame both ways).
"""

from __future__ import annotations

import binascii

CRC_INIT = 0xFFFF


def crc16_ccitt_false(data: bytes | bytearray | memoryview, crc: int = CRC_INIT) -> int:
    """CRC of ``data``, continuing from ``crc`` (pass a previous result to chain buffers)."""
    return binascii.crc_hqx(data, crc)
