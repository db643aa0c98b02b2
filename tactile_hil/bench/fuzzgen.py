"""Hostile datagrams for the X-Plane socket: random, mutated from real captures, and well
formed with a non-finite or impossible number in each field in turn. Seeded, so a run can
be repeated."""

from __future__ import annotations

import random
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import tactile_hil.sim.xplane
from tactile_hil.sim.xplane.codec import encode_data, encode_dref, encode_rref_reply

CAPTURES = Path(tactile_hil.sim.xplane.__file__).parent / "captures"
POISON = (float("nan"), float("inf"), float("-inf"), 3.4e38, -3.4e38, 1e6, -1e6, 1e-45, -0.0)
PROLOGUES = (b"RREF,", b"RREF\0", b"DATA*", b"DREF+", b"BECN\0", b"VEHX\0", b"RPOS4", b"XXXX\0")


def capture_packets() -> list[bytes]:
    """The real captures as single datagrams (the DREF+ file holds 509-byte rows)."""
    out = []
    for path in sorted(CAPTURES.glob("*.bin")):
        blob = path.read_bytes()
        step = 509 if "21x509" in path.name else len(blob)
        out += [blob[i : i + step] for i in range(0, len(blob), step)]
    return out


def _mutated(rng: random.Random, base: bytes) -> bytes:
    data = bytearray(base)
    kind = rng.randrange(5)
    if kind == 0 and data:  # flip bits
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
    elif kind == 1:  # cut short
        del data[rng.randrange(len(data) + 1) :]
    elif kind == 2:  # grow
        data += rng.randbytes(rng.randint(1, 600))
    elif kind == 3:  # another prologue on the same body
        data[:5] = rng.choice(PROLOGUES)
    elif len(data) >= 9:  # a float32 slot made non-finite
        at = 5 + 4 * rng.randrange((len(data) - 5) // 4)
        data[at : at + 4] = struct.pack("<f", rng.choice(POISON))
    return bytes(data)


def _poisoned_rref(rng: random.Random, indices: list[int], n: int) -> bytes:
    """A well-formed reply for ``indices`` with field ``n % len`` poisoned."""
    pairs = [(i, rng.uniform(-100.0, 100.0)) for i in indices]
    k = n % len(pairs)
    pairs[k] = (pairs[k][0], POISON[(n // len(pairs)) % len(POISON)])
    return encode_rref_reply(pairs)


def datagrams(n: int, indices: list[int], seed: int = 11) -> Iterator[bytes]:
    """``n`` hostile datagrams; ``indices``: the RREF indices the daemon subscribed."""
    rng = random.Random(seed)
    bases = [*capture_packets(), encode_rref_reply([(i, 1.0) for i in indices])]
    for k in range(n):
        pick = k % 8
        if pick < 3:
            yield _poisoned_rref(rng, indices, k)
        elif pick < 6:
            yield _mutated(rng, rng.choice(bases))
        elif pick == 6:
            yield rng.randbytes(rng.randint(0, 1500))
        else:  # other kinds, with poison in every slot
            slots = [rng.choice(POISON) for _ in range(8)]
            yield (
                encode_data([(rng.randrange(200), slots)], marker=b"*")
                if k % 2
                else (encode_dref(f"sim/x{k}[0]", rng.choice(POISON), marker=b"+"))
            )


def counted_by_daemon(s: dict[str, Any]) -> int:
    """The datagrams the daemon's sim stats (``status``) account for, by any outcome."""
    codec = s["codec"]
    drops = codec["truncated"] + codec["oversized"] + codec["unknown"] + codec["inconsistent"]
    return int(
        s["accepted"] + s["foreign"] + drops + s["unexpected"] + s["unsubscribed"]
        + s["kernel_dropped"]
    )  # fmt: skip
