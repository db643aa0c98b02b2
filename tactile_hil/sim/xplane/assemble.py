"""Build AircraftState from X-Plane's RREF replies, DATA rows or DREF+ output (pure:
time passed in).

RREF values arrive one dataref at a time and any of them can stop, so each field keeps
its own receive time; AircraftState.quality then tells a fresh field from an old one.
A field never received is NaN and has no stamp (quality BAD). A value that is not
plausible (model.PLAUSIBLE: NaN, infinite, or beyond what an aircraft reports) is stored as
NaN and the field marked BAD until a plausible value arrives; each one is counted.

:class:`StateAssembler` reads the version map; the values, stamps and BAD flags live in
its core, of which there are two (docs/xplane.md, "The compiled assembler"):

* the compiled one (``_assemble.c``, what runs): C arrays indexed by field, the RREF
  index -> (field, scale) map and the PLAUSIBLE bounds handed over once, and ``state``
  building the AircraftState at its slots' offsets. After an idle wait the Python storage
  cost tens of µs of cold code a datagram.
* :class:`ReferenceCore`, the same in Python: readable, and what the compiled one is
  compared against after any sequence of packets (tests/test_xplane_assemble_core.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Protocol

from tactile_hil.errors import compiled
from tactile_hil.model import PLAUSIBLE, AircraftState
from tactile_hil.sim.xplane.codec import (
    NOT_SENT,
    DataPacket,
    DecodeStats,
    DrefValue,
    RrefReply,
    decode_from_xplane,
)
from tactile_hil.sim.xplane.versions import STATE_FIELDS, VersionMap, conversions

with compiled("tactile_hil.sim.xplane._assemble"):
    from tactile_hil.sim.xplane import _assemble

FIELD = {name: i for i, name in enumerate(STATE_FIELDS)}  # a core's fields are these indices
Pairs = Sequence[tuple[int, float]]
Subscriptions = tuple[tuple[int, float], ...]  # per RREF index from the first: (field, scale)


class AssemblerCore(Protocol):
    """The storage of a StateAssembler."""

    @property
    def rejected(self) -> int:
        """Values not plausible so far, stored as NaN with the field BAD."""

    def rref(self, pairs: Pairs, now_s: float) -> int:
        """Take the (RREF index, raw) pairs of the subscribed indices; how many."""

    def read_rref(
        self, datagram: bytes | memoryview, size: int, subscribed: frozenset[int], now_s: float
    ) -> int:
        """Take the RREF reply in ``datagram[:size]`` if every index in it is one of this
        core's subscriptions and in ``subscribed``: how many pairs. Else -1, and nothing is
        taken (the datagram is left to the codec and the intake, which count it)."""

    def take(self, pairs: Pairs, now_s: float) -> int:
        """Take the (field, value) pairs received at ``now_s``; how many."""

    def state(self, now_s: float) -> AircraftState:
        """The current picture; ``t_s`` is ``now_s`` (X-Plane gives no sim time here)."""


class ReferenceCore:
    """The storage in Python dicts keyed by field name."""

    def __init__(self, first_index: int, subscriptions: Subscriptions) -> None:
        self._rref = {first_index + i: sub for i, sub in enumerate(subscriptions)}
        self._values: dict[str, float] = {}
        self._stamps: dict[str, float] = {}
        self._bad: set[str] = set()
        self.rejected = 0

    def take(self, pairs: Pairs, now_s: float) -> int:
        values, stamps, bad = self._values, self._stamps, self._bad
        for field, value in pairs:
            name = STATE_FIELDS[field]
            stamps[name] = now_s
            lo, hi = PLAUSIBLE[name]
            if lo <= value <= hi:  # model.plausible, inline
                values[name] = value
                bad.discard(name)
            else:
                values[name] = math.nan
                bad.add(name)
                self.rejected += 1
        return len(pairs)

    def read_rref(
        self, datagram: bytes | memoryview, size: int, subscribed: frozenset[int], now_s: float
    ) -> int:
        reply = decode_from_xplane(bytes(memoryview(datagram)[:size]), DecodeStats())
        if not isinstance(reply, RrefReply):
            return -1
        if not all(index in self._rref and index in subscribed for index, _ in reply.values):
            return -1
        return self.rref(reply.values, now_s)

    def rref(self, pairs: Pairs, now_s: float) -> int:
        rref = self._rref
        owned = [(rref[index], raw) for index, raw in pairs if index in rref]
        return self.take([(field, raw * scale) for (field, scale), raw in owned], now_s)

    def state(self, now_s: float) -> AircraftState:
        v, nan = self._values, math.nan
        return AircraftState(
            t_s=now_s,
            lat_deg=v.get("lat_deg", nan),
            lon_deg=v.get("lon_deg", nan),
            alt_msl_m=v.get("alt_msl_m", nan),
            alt_agl_m=v.get("alt_agl_m", nan),
            v_north_mps=v.get("v_north_mps", nan),
            v_east_mps=v.get("v_east_mps", nan),
            v_down_mps=v.get("v_down_mps", nan),
            ias_kt=v.get("ias_kt", nan),
            tas_kt=v.get("tas_kt", nan),
            pitch_deg=v.get("pitch_deg", nan),
            roll_deg=v.get("roll_deg", nan),
            heading_true_deg=v.get("heading_true_deg", nan),
            alpha_deg=v.get("alpha_deg", nan),
            beta_deg=v.get("beta_deg", nan),
            nx_g=v.get("nx_g", nan),
            ny_g=v.get("ny_g", nan),
            nz_g=v.get("nz_g", nan),
            a_north_mps2=v.get("a_north_mps2", nan),
            a_east_mps2=v.get("a_east_mps2", nan),
            a_down_mps2=v.get("a_down_mps2", nan),
            stamp_s=dict(self._stamps),
            bad=frozenset(self._bad),
        )


def compiled_core(first_index: int, subscriptions: Subscriptions) -> AssemblerCore:
    """The compiled storage: every AircraftState value field with its PLAUSIBLE bounds."""
    bounds = tuple(PLAUSIBLE[name] for name in STATE_FIELDS)
    state_fields = ("t_s", *STATE_FIELDS, "stamp_s", "bad")  # the order _assemble.c fills
    return _assemble.Assembler(
        STATE_FIELDS, bounds, first_index, subscriptions, AircraftState, state_fields
    )


class StateAssembler:
    """Latest value and receive time of every AircraftState field the map names.

    RREF sender indices are ``first_index`` + the field's position in the map, so the
    caller can keep other indices (the version dataref, pilot controls) apart. ``core``
    makes the storage (:func:`compiled_core` or :class:`ReferenceCore`).
    """

    def __init__(
        self,
        vmap: VersionMap,
        first_index: int = 0,
        core: Callable[[int, Subscriptions], AssemblerCore] = compiled_core,
    ) -> None:
        convs = conversions(vmap)
        self.first_index = first_index
        self._owned = range(first_index, first_index + len(convs))
        self._data: dict[int, list[tuple[int, int, float]]] = {}
        for c in convs:
            if c.data_group is not None and c.data_slot is not None:
                self._data.setdefault(c.data_group, []).append(
                    (c.data_slot, FIELD[c.state_field], c.data_scale)
                )
        # DREF+ ("Dataref Read/Write" output) names a dataref element: "name[0]".
        self._by_name = {f"{c.dataref}[0]": (FIELD[c.state_field], c.rref_scale) for c in convs}
        self.subscriptions = tuple((first_index + i, c.dataref) for i, c in enumerate(convs))
        self.data_groups = tuple(sorted(self._data))
        self._core = core(first_index, tuple((FIELD[c.state_field], c.rref_scale) for c in convs))

    @property
    def rejected(self) -> int:
        """Values not plausible, stored as NaN with the field BAD."""
        return self._core.rejected

    def owns(self, index: int) -> bool:
        """True if RREF sender ``index`` is one of this assembler's subscriptions."""
        return index in self._owned

    def read_rref(
        self, datagram: bytes | memoryview, size: int, subscribed: frozenset[int], now_s: float
    ) -> int:
        """The RREF reply in ``datagram[:size]``, read straight from its bytes if every
        index in it is one of this assembler's and in ``subscribed``: how many pairs it
        took. Else -1, nothing taken: decode it and :meth:`apply_rref` what is owned."""
        return self._core.read_rref(datagram, size, subscribed, now_s)

    def apply_rref(self, reply: RrefReply, now_s: float) -> int:
        """Take the pairs whose index this assembler owns; returns how many it took."""
        return self._core.rref(reply.values, now_s)

    def apply_dref(self, pkt: DrefValue, now_s: float) -> bool:
        """Take a DREF+ output row if it names a dataref of the map (same units as RREF)."""
        target = self._by_name.get(pkt.dataref)
        if target is None:
            return False
        field, scale = target
        self._core.take([(field, pkt.value * scale)], now_s)
        return True

    def apply_data(self, pkt: DataPacket, now_s: float) -> int:
        """Take the slots of the rows the map reads; returns how many fields changed.

        A -999 slot means X-Plane did not send it: the field keeps its older stamp.
        """
        sent = [
            (field, row.values[slot] * scale)
            for row in pkt.rows
            for slot, field, scale in self._data.get(row.index, ())
            if row.values[slot] != NOT_SENT
        ]
        return self._core.take(sent, now_s)

    def state(self, now_s: float) -> AircraftState:
        """The current picture; ``t_s`` is ``now_s`` (X-Plane gives no sim time here)."""
        return self._core.state(now_s)
