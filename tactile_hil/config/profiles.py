"""``--aircraft auto``: which aircraft file X-Plane's loaded aircraft is, or a profile
built from what X-Plane reports of it. Pure but for :func:`load_fleet` (it reads the files).

An aircraft file claims X-Plane aircraft in its ``match:`` list: ICAO type codes
(``sim/aircraft/view/acf_ICAO``) and globs on the .acf file's name (the last part of
``sim/aircraft/view/acf_relative_path``). A file-name glob names a model, an ICAO code a
type, so a file-name match wins. No file matching: ``generic.yaml`` with X-Plane's own
V-speeds and load limits where it reports them (see :func:`fallback_profile`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from fnmatch import fnmatchcase
from pathlib import PureWindowsPath
from typing import Any, Literal

from pydantic import ValidationError

from tactile_hil.config.aircraft import (
    ACF_SUFFIX,
    AircraftConfig,
    load_aircraft,
)
from tactile_hil.config.loader import CONFIG_ROOT, describe_validation_error
from tactile_hil.errors import ConfigError

GENERIC = "generic"
# V_s,inv = V_s sqrt(CL_max / |CL_min|) with |CL_min| ~ 0.65 CL_max, as in docs/aircraft.md.
INVERTED_STALL_RATIO = 1.0 / math.sqrt(0.65)
How = Literal["configured", "matched", "fallback", "identifying"]


@dataclass(frozen=True, slots=True)
class ReportedLimits:
    """What X-Plane reports of the loaded aircraft (NaN: not reported, or not a value).

    The V-speeds are the author's entries in Plane Maker, indicated knots, not corrected
    for weight."""

    vne_kt: float = math.nan  # sim/aircraft/view/acf_Vne
    vs_kt: float = math.nan  # acf_Vs: stall, clean
    vso_kt: float = math.nan  # acf_Vso: stall, landing configuration
    vfe_kt: float = math.nan  # acf_Vfe: flaps fully extended
    n_pos_g: float = math.nan  # acf_Gpos
    n_neg_g: float = math.nan  # acf_Gneg


@dataclass(frozen=True, slots=True)
class AircraftChoice:
    """The profile in use and why: ``warnings`` are shown, ``alerts`` name what was
    needed but missing (the generic file's value stands in)."""

    aircraft: AircraftConfig
    how: How
    icao: str = ""
    acf_file: str = ""
    warnings: tuple[str, ...] = ()
    alerts: tuple[str, ...] = ()
    reported: ReportedLimits | None = None  # what X-Plane said of it (auto only)

    def summary(self) -> dict[str, object]:
        """For ``status``, the recording's events and the web view."""
        a = self.aircraft
        return {
            "name": a.name,
            "how": self.how,
            "icao": self.icao,
            "acf_file": self.acf_file,
            "warnings": list(self.warnings),
            "alerts": list(self.alerts),
            "xplane_limits": None if self.reported is None else _reported(self.reported),
            "limits": {
                "vne_kt": a.vne_kt,
                "vs_kt": a.vs_kt,
                "n_pos_g": a.n_pos_g,
                "n_neg_g": a.n_neg_g,
            },
        }


def _reported(limits: ReportedLimits) -> dict[str, float | None]:
    """As JSON can carry it: null for what X-Plane did not report."""
    return {k: (v if math.isfinite(v) else None) for k, v in asdict(limits).items()}


def acf_file_name(acf_path: str) -> str:
    """The .acf file's name from X-Plane's path (either slash: X-Plane runs on Windows)."""
    return PureWindowsPath(acf_path).name


def load_fleet() -> tuple[AircraftConfig, ...]:
    """Every ``config/aircraft/*.yaml`` but the generic one, in file-name order.

    Raises ConfigError naming the file: one a broken ``match:`` entry spoils, or one that
    claims an entry another file claims already.
    """
    fleet: list[AircraftConfig] = []
    claimed: dict[str, str] = {}
    for path in sorted((CONFIG_ROOT / "aircraft").glob("*.yaml")):
        if path.stem == GENERIC:
            continue
        aircraft = load_aircraft(str(path))
        for i, entry in enumerate(aircraft.match):
            other = claimed.setdefault(entry.lower(), path.name)
            if other != path.name:
                raise ConfigError(str(path), f"match[{i}]", f"{entry!r} is claimed by {other} too")
        fleet.append(aircraft)
    return tuple(fleet)


def match_aircraft(
    fleet: tuple[AircraftConfig, ...], icao: str, acf_path: str
) -> AircraftConfig | None:
    """The file whose ``match:`` names the aircraft: a file-name glob first, then the
    ICAO code; case does not matter. None if no file does."""
    name = acf_file_name(acf_path).lower()
    code = icao.strip().upper()
    globs = [(a, e.lower()) for a in fleet for e in a.match if e.lower().endswith(ACF_SUFFIX)]
    for aircraft, pattern in globs:
        if name and fnmatchcase(name, pattern):
            return aircraft
    for aircraft in fleet:
        if code and code in (e.upper() for e in aircraft.match):
            return aircraft
    return None


def choose_aircraft(
    fleet: tuple[AircraftConfig, ...],
    generic: AircraftConfig,
    icao: str,
    acf_path: str,
    reported: ReportedLimits,
) -> AircraftChoice:
    """The profile for the aircraft X-Plane names: the matching file, else the fallback."""
    acf_file = acf_file_name(acf_path)
    found = match_aircraft(fleet, icao, acf_path)
    if found is not None:
        return AircraftChoice(found, "matched", icao, acf_file, reported=reported)
    aircraft, alerts = fallback_profile(generic, reported)
    who = f"ICAO {icao or '(none)'}, {acf_file or '(no .acf name)'}"
    warning = (
        f"no aircraft file matches {who}: generic profile with X-Plane's own V-speeds "
        "where it reports them"
    )
    return AircraftChoice(aircraft, "fallback", icao, acf_file, (warning,), alerts, reported)


def _positive(value: float) -> float | None:
    return value if math.isfinite(value) and value > 0.0 else None


def fallback_profile(
    generic: AircraftConfig, reported: ReportedLimits
) -> tuple[AircraftConfig, tuple[str, ...]]:
    """``generic`` with X-Plane's V_NE, V_s and load limits where reported; each needed
    value X-Plane lacks keeps the generic one and gives an alert naming its dataref."""
    taken: dict[str, Any] = {}
    alerts: list[str] = []
    needed = (
        ("vne_kt", "acf_Vne", _positive(reported.vne_kt)),
        ("vs_kt", "acf_Vs", _positive(reported.vs_kt)),
        ("n_pos_g", "acf_Gpos", _positive(reported.n_pos_g)),
        # Authors enter the negative limit with either sign.
        ("n_neg_g", "acf_Gneg", None if (g := _positive(abs(reported.n_neg_g))) is None else -g),
    )
    for key, dataref, value in needed:
        if value is None:
            alerts.append(
                f"X-Plane reports no {dataref}: {key} {getattr(generic, key):g} "
                "from the generic profile"
            )
        else:
            taken[key] = value
    vs = float(taken.get("vs_kt", generic.vs_kt))
    vne = float(taken.get("vne_kt", generic.vne_kt))
    derived = {
        "name": f"{GENERIC} (X-Plane)",
        "vs_inverted_kt": min(vs * INVERTED_STALL_RATIO, 0.95 * vne),
        "min_flying_ias_kt": min(generic.min_flying_ias_kt, 0.5 * vs),
        # Where a JSBSim flight of it would start: only checked, X-Plane flies it.
        "initial": generic.initial.model_copy(update={"ias_kt": 0.5 * (vs + vne)}),
    }
    try:
        profile = AircraftConfig.model_validate(
            {**generic.model_dump(), **derived, **taken, "match": ()}
        )
    except ValidationError as exc:
        key, reason = describe_validation_error(exc)
        alerts.append(f"X-Plane's limits do not fit together ({key}: {reason}): generic profile")
        return generic, tuple(alerts)
    return profile, tuple(alerts)
