"""Build AircraftState from X-Plane's RREF replies, DATA rows or DREF+ output (pure:
time passed in).

RREF values arrive one dataref at a time and any of them can stop, so each field keeps
its own receive time; AircraftState.quality then tells a fresh field from an old one.
A field never received is NaN and has no stamp (quality BAD). A value that is not
plausible (model.PLAUSIBLE: NaN, infinite, or beyond what an aircraft reports) is stored as
NaN and the field marked BAD until a plausible value arrives; each one is counted.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from tactile_hil.model import PLAUSIBLE, AircraftState
from tactile_hil.sim.xplane.codec import NOT_SENT, DataPacket, DrefValue, RrefReply
from tactile_hil.sim.xplane.versions import VersionMap, conversions


class StateAssembler:
    """Latest value and receive time of every AircraftState field the map names.

    RREF sender indices are ``first_index`` + the field's position in the map, so the
    caller can keep other indices (the version dataref, pilot controls) apart.
    """

    def __init__(self, vmap: VersionMap, first_index: int = 0) -> None:
        convs = conversions(vmap)
        self.first_index = first_index
        self._rref = {first_index + i: (c.state_field, c.rref_scale) for i, c in enumerate(convs)}
        self._data: dict[int, list[tuple[int, str, float]]] = {}
        for c in convs:
            if c.data_group is not None and c.data_slot is not None:
                self._data.setdefault(c.data_group, []).append(
                    (c.data_slot, c.state_field, c.data_scale)
                )
        # DREF+ ("Dataref Read/Write" output) names a dataref element: "name[0]".
        self._by_name = {f"{c.dataref}[0]": (c.state_field, c.rref_scale) for c in convs}
        self.subscriptions = tuple((first_index + i, c.dataref) for i, c in enumerate(convs))
        self.data_groups = tuple(sorted(self._data))
        self._values: dict[str, float] = {}
        self._stamps: dict[str, float] = {}
        self._bad: set[str] = set()
        self.rejected = 0  # values not plausible, stored as NaN with the field BAD

    def _take(self, fields: Iterable[tuple[str, float]], now_s: float) -> int:
        """Store each (field, value) received at ``now_s``; how many there were."""
        # hot path: every field of every datagram, so one call for all, not one each.
        values, stamps, bad = self._values, self._stamps, self._bad
        taken = 0
        for name, value in fields:
            taken += 1
            stamps[name] = now_s
            lo, hi = PLAUSIBLE[name]
            if lo <= value <= hi:  # model.plausible, inline
                values[name] = value
                bad.discard(name)
            else:
                values[name] = math.nan
                bad.add(name)
                self.rejected += 1
        return taken

    def owns(self, index: int) -> bool:
        """True if RREF sender ``index`` is one of this assembler's subscriptions."""
        return index in self._rref

    def apply_rref(self, reply: RrefReply, now_s: float) -> int:
        """Take the pairs whose index this assembler owns; returns how many it took."""
        rref = self._rref
        owned = [(rref[index], raw) for index, raw in reply.values if index in rref]
        return self._take([(name, raw * scale) for (name, scale), raw in owned], now_s)

    def apply_dref(self, pkt: DrefValue, now_s: float) -> bool:
        """Take a DREF+ output row if it names a dataref of the map (same units as RREF)."""
        target = self._by_name.get(pkt.dataref)
        if target is None:
            return False
        name, scale = target
        self._take([(name, pkt.value * scale)], now_s)
        return True

    def apply_data(self, pkt: DataPacket, now_s: float) -> int:
        """Take the slots of the rows the map reads; returns how many fields changed.

        A -999 slot means X-Plane did not send it: the field keeps its older stamp.
        """
        sent = [
            (name, row.values[slot] * scale)
            for row in pkt.rows
            for slot, name, scale in self._data.get(row.index, ())
            if row.values[slot] != NOT_SENT
        ]
        return self._take(sent, now_s)

    def state(self, now_s: float) -> AircraftState:
        """The current picture; ``t_s`` is ``now_s`` (X-Plane gives no sim time here)."""
        v = self._values
        nan = math.nan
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
            stamp_s=dict(self._stamps),
            bad=frozenset(self._bad),
        )
