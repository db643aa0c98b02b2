"""Which aircraft X-Plane flies, read over RREF: sans-IO, time passed in.

X-Plane names the loaded aircraft in byte-array datarefs: ``sim/aircraft/view/acf_ICAO``
(byte[40], the ICAO type code its author entered) and, from X-Plane 12,
``sim/aircraft/view/acf_relative_path`` (the .acf file's path under the install: asked
for only once X-Plane's version says it has one).
RREF reads an array one element at a time, ``name[i]``, and every value arrives as a
float32, so a string is one subscription per byte: byte ``i`` comes as the float of its
code. The string ends at its first NUL. Its V-speeds and load limits are plain floats
(``acf_Vne`` and the rest, indicated knots and g).

Bytes come in any order, spread over several replies, and a lost datagram leaves holes:
a string is known only once every byte up to its NUL has arrived, and an identity is
handed on only once it has stayed the same for ``SETTLE_S`` (an aircraft being loaded, or
a reply lost in the middle of a change, is never taken for a new aircraft). A byte is
taken as X-Plane may send it, unsigned (0-255) or signed (-128-127); any other value is
not a byte and is counted. Non-ASCII bytes decode as UTF-8 where they are, else each as
U+FFFD: the text is shown and matched, never trusted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tactile_hil.config.profiles import ReportedLimits

ICAO_DATAREF = "sim/aircraft/view/acf_ICAO"
ICAO_BYTES = 40  # byte[40] in DataRefs.txt
PATH_DATAREF = "sim/aircraft/view/acf_relative_path"
# byte[] of no stated size: the first 160 bytes hold every path of the default fleet
# ("Aircraft/Laminar Research/Cessna 172 SP/Cessna_172SP_G1000.acf" is 61); a longer one
# is cut there and its file name is lost (the ICAO code still matches).
PATH_BYTES = 160
LIMIT_DATAREFS = {
    "vne_kt": "sim/aircraft/view/acf_Vne",
    "vs_kt": "sim/aircraft/view/acf_Vs",
    "vso_kt": "sim/aircraft/view/acf_Vso",
    "vfe_kt": "sim/aircraft/view/acf_Vfe",
    "n_pos_g": "sim/aircraft/view/acf_Gpos",
    "n_neg_g": "sim/aircraft/view/acf_Gneg",
}
RATE_HZ = 2  # a change shows within a second or two; ~400 pairs/s
SETTLE_S = 1.0


@dataclass(frozen=True, slots=True)
class Identity:
    """The aircraft X-Plane named, with what it reports of its limits."""

    icao: str
    acf_path: str
    limits: ReportedLimits


class ByteString:
    """One byte-array dataref, filled element by element."""

    def __init__(self, size: int) -> None:
        self._bytes: list[int | None] = [None] * size
        # text() of the bytes as they are; recomputed only after a byte changed (the same
        # bytes come again at RATE_HZ, and settled() asks at every datagram).
        self._text: str | None = None
        self._stale = True

    def __len__(self) -> int:
        return len(self._bytes)

    def put(self, offset: int, value: float) -> bool:
        """Byte ``offset`` is ``value``; False (not taken) if that is no byte."""
        if not (math.isfinite(value) and value == int(value) and -128 <= value <= 255):
            return False
        byte = int(value) & 0xFF
        if self._bytes[offset] != byte:
            self._bytes[offset] = byte
            self._stale = True
        return True

    def text(self) -> str | None:
        """The string up to its NUL (or all of it, cut at the array's end); None while a
        byte before the NUL is missing."""
        if self._stale:
            self._text, self._stale = self._decode(), False
        return self._text

    def _decode(self) -> str | None:
        out = bytearray()
        for byte in self._bytes:
            if byte is None:
                return None
            if byte == 0:
                break
            out.append(byte)
        return out.decode("utf-8", errors="replace")


class IdentityReader:
    """Owns the RREF indices from ``first_index`` on: the ICAO bytes, the path bytes, the
    limits. ``apply`` each pair, then ask ``settled``."""

    def __init__(self, first_index: int) -> None:
        self.first_index = first_index
        self.icao = ByteString(ICAO_BYTES)
        self.path = ByteString(PATH_BYTES)
        self._limits: dict[str, float] = {}
        self._names = tuple(LIMIT_DATAREFS)
        # [lo, hi): the RREF indices this reader owns (the caller filters a reply's pairs).
        self.index_range = (first_index, first_index + ICAO_BYTES + PATH_BYTES + len(self._names))
        self._identity: Identity | None = None  # what settled() built, until a limit changes
        self.rejected = 0  # values that are not a byte
        self._candidate: tuple[str, str] | None = None
        self._since_s = math.inf
        # X-Plane 12 has acf_relative_path, 11 does not: None until the version is known.
        self.path_expected: bool | None = None

    def subscriptions(self) -> list[tuple[int, str]]:
        """(RREF index, dataref) of every element this reader reads."""
        subs = [(self.first_index + i, f"{ICAO_DATAREF}[{i}]") for i in range(ICAO_BYTES)]
        base = self.first_index + ICAO_BYTES
        if self.path_expected:
            subs += [(base + i, f"{PATH_DATAREF}[{i}]") for i in range(PATH_BYTES)]
        base += PATH_BYTES
        subs += [(base + i, LIMIT_DATAREFS[name]) for i, name in enumerate(self._names)]
        return subs

    def apply(self, index: int, value: float) -> None:
        """Take one RREF pair of an index this reader owns."""
        offset = index - self.first_index
        if offset < ICAO_BYTES:
            self.rejected += not self.icao.put(offset, value)
        elif offset < ICAO_BYTES + PATH_BYTES:
            self.rejected += not self.path.put(offset - ICAO_BYTES, value)
        else:
            name = self._names[offset - ICAO_BYTES - PATH_BYTES]
            if self._limits.get(name) != value:
                self._limits[name] = value
                self._identity = None

    def settled(self, now_s: float) -> Identity | None:
        """The identity, once the version is known, its ICAO code (and on X-Plane 12 its
        path) whole and it has not changed for SETTLE_S; else None."""
        icao = self.icao.text()
        path = self.path.text() if self.path_expected else ""
        if self.path_expected is None or icao is None or path is None:
            return None
        candidate = (icao, path)
        if candidate != self._candidate:
            # Another aircraft: its limits are the ones that arrive from now on (they
            # come again, with its bytes, well within SETTLE_S), never the last one's.
            self._candidate, self._since_s = candidate, now_s
            self._limits.clear()
            self._identity = None
        if now_s - self._since_s < SETTLE_S:
            return None
        if self._identity is None:
            self._identity = Identity(icao, path, ReportedLimits(**self._limits))
        return self._identity


DEFAULT_IDENTITY = "C172|Aircraft/Laminar Research/Cessna 172 SP/Cessna_172SP.acf"


def identity_values(spec: str) -> dict[str, float]:
    """What X-Plane answers for each dataref naming one aircraft (the fake X-Plane serves
    it): ``ICAO|PATH`` and optionally ``|VNE,VS,VSO,VFE,GPOS,GNEG`` (an empty one is not
    answered). The strings go out byte by byte, NULs to the array's end.

    Raises ValueError for a spec that is not of this form."""
    icao, _, rest = spec.partition("|")
    path, _, limits = rest.partition("|")
    out: dict[str, float] = {}
    for dataref, text, size in ((ICAO_DATAREF, icao, ICAO_BYTES), (PATH_DATAREF, path, PATH_BYTES)):
        raw = text.encode("utf-8")[:size]
        for i in range(size):
            out[f"{dataref}[{i}]"] = float(raw[i]) if i < len(raw) else 0.0
    values = limits.split(",") if limits else []
    if len(values) > len(LIMIT_DATAREFS):
        raise ValueError(f"{spec!r}: at most {len(LIMIT_DATAREFS)} limits after the path")
    for dataref, value in zip(LIMIT_DATAREFS.values(), values, strict=False):
        if value.strip():
            out[dataref] = float(value)
    return out
