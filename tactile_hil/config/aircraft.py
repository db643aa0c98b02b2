"""Aircraft data: the JSBSim model to fly and the flight-envelope limits of paper section 4.1.

One YAML file per aircraft under ``config/aircraft/``; ``config/example.yaml`` lists every
key with its unit and default. Speeds are indicated airspeeds in knots, as the pilot's
handbook gives them; the envelope converts to SI where the equations need it.
"""

from __future__ import annotations

import re
from typing import Annotated, Self

from pydantic import AfterValidator, Field, model_validator

from tactile_hil.config.loader import StrictModel, config_path, load_model

DEFAULT_AIRCRAFT = "c172p"
AUTO = "auto"  # with --source xplane: the file whose match: list names X-Plane's aircraft
# An ICAO aircraft type designator (ICAO Doc 8643): a letter, then 1-3 letters or digits.
ICAO_TYPE = re.compile(r"[A-Z][A-Z0-9]{1,3}")
ACF_SUFFIX = ".acf"


def check_match_entry(entry: str) -> str:
    """One ``match:`` entry: an ICAO type code (``C172``) or an .acf file-name glob
    (``Cessna_172*.acf``); raises ValueError saying which form it misses."""
    if entry.lower().endswith(ACF_SUFFIX):
        if "/" in entry or "\\" in entry:
            raise ValueError(f"{entry!r}: a file-name pattern names the .acf file, not a folder")
        return entry
    if ICAO_TYPE.fullmatch(entry):
        return entry
    raise ValueError(
        f"{entry!r} is neither an ICAO type code (a capital letter and 1-3 capitals or "
        "digits, e.g. C172) nor an .acf file-name pattern (e.g. Cessna_172*.acf)"
    )


MatchEntry = Annotated[str, AfterValidator(check_match_entry)]


class BankHeightLimit(StrictModel):
    """Eq 15: wings level at or below ``wings_level_at_or_below_m`` above terrain, then the
    bank limit rises linearly by ``ramp_bank_deg`` over ``ramp_height_m`` (paper: 0° up to
    2 m, 20° at 15 m) and keeps rising at that slope until the overall limit caps it."""

    wings_level_at_or_below_m: float = Field(default=2.0, ge=0.0)
    ramp_height_m: float = Field(default=13.0, gt=0.0)
    ramp_bank_deg: float = Field(default=20.0, gt=0.0)
    # "Wings level" read as |bank| within this: an exact 0 deg limit alerts in every flare.
    wings_level_tolerance_deg: float = Field(default=2.0, gt=0.0)


class ProximityBands(StrictModel):
    """How far inside each limit its proximity starts rising from 0 (reaching 1 at the limit).

    Proximity = clip(1 - margin / band, 0, 1): linear through the band. The bands are the
    warning distance a pilot needs to react: about 1-2 s of typical rate in each axis.
    """

    gamma_deg: float = Field(default=6.0, gt=0.0)  # ~2 s of a 3 deg/s flight-path change
    pitch_deg: float = Field(default=5.0, gt=0.0)  # ~1-2 s of a brisk pitch rate
    bank_deg: float = Field(default=10.0, gt=0.0)  # ~1 s at a GA roll rate of 10-15 deg/s
    nz_g: float = Field(default=0.5, gt=0.0)  # ~0.5 s of a 1 g/s pull


class InitialConditions(StrictModel):
    """Where the JSBSim flight starts (trimmed, wings level, at ``gamma`` 0)."""

    alt_msl_m: float = Field(default=1500.0, gt=0.0)
    terrain_elevation_m: float = Field(default=0.0, ge=-500.0)
    ias_kt: float = Field(gt=0.0)
    heading_deg: float = Field(default=0.0, ge=0.0, lt=360.0)
    lat_deg: float = Field(default=47.0, ge=-89.0, le=89.0)
    lon_deg: float = Field(default=-122.0, ge=-180.0, le=180.0)
    throttle: float = Field(default=0.7, ge=0.0, le=1.0)  # first guess before JSBSim trims it


class PilotGains(StrictModel):
    """Gains of the scripted pilot (tactile_hil.sim.pilot); per aircraft, because a Cessna's
    elevator and an F-16's g-command stick need very different authority.

    Control outputs are normalised stick/throttle in [-1, 1] / [0, 1].
    """

    nz_kp_per_g: float = 0.25  # elevator per g of normal-load-factor error
    nz_ki_per_g_s: float = 0.5  # integral of the same
    q_kd_per_dps: float = 0.02  # elevator per deg/s of pitch rate (damping)
    gamma_k_per_s: float = 0.6  # commanded flight-path rate per unit flight-path error
    height_k_deg_per_m: float = 0.2  # flight-path command per metre of height error
    nz_cmd_min_g: float = -0.5  # the pilot's own load-factor limits in gamma mode
    nz_cmd_max_g: float = 2.5
    bank_kp_per_deg: float = 0.03  # aileron per deg of bank error
    p_kd_per_dps: float = 0.01  # aileron per deg/s of roll rate (damping)
    bank_ki_per_deg_s: float = 0.005
    heading_k_deg_per_deg: float = 1.5  # bank command per deg of track error
    heading_max_bank_deg: float = 30.0
    speed_kp_per_kt: float = 0.05  # throttle per kt of IAS error
    speed_ki_per_kt_s: float = 0.01
    beta_k_per_deg: float = 0.05  # rudder per deg of sideslip (turn coordination)


class AircraftConfig(StrictModel):
    """One aircraft: JSBSim model, envelope data (paper section 4.1), sim start, pilot gains."""

    name: str
    # What X-Plane's loaded aircraft must be for --aircraft auto to pick this file: ICAO
    # type codes (sim/aircraft/view/acf_ICAO) or globs on the .acf file's name.
    match: tuple[MatchEntry, ...] = ()
    jsbsim_model: str  # a folder under jsbsim.get_default_root_dir()/aircraft
    description: str = ""
    # Speeds (indicated, kt) and load factors of the V-n diagram.
    vne_kt: float = Field(gt=0.0)  # never-exceed speed: V_lim,U of eq 13
    vs_kt: float = Field(gt=0.0)  # 1 g stall speed, clean: V_lim,L of eq 14
    vs_inverted_kt: float = Field(gt=0.0)  # -1 g (inverted) stall speed, for n_min(V)
    n_pos_g: float = Field(gt=1.0)  # positive limit load factor
    n_neg_g: float = Field(lt=0.0)  # negative limit load factor
    k_per_s: float = Field(gt=0.0)  # eq 12: dV/dt_lim = k (V_lim - V)
    # Attitude limits (paper: theta in [-10, +20] deg, |phi| <= 60 deg).
    pitch_max_deg: float = 20.0
    pitch_min_deg: float = -10.0
    bank_max_deg: float = Field(default=60.0, gt=0.0, le=180.0)
    bank_height: BankHeightLimit = BankHeightLimit()
    bands: ProximityBands = ProximityBands()
    # Guards: below min_flying_ias_kt or at or below ground_agl_m the aircraft is taken
    # to be on the ground, where the gamma (eq 13-14) and V-n limits do not bind.
    min_flying_ias_kt: float = Field(gt=0.0)
    ground_agl_m: float = Field(default=2.0, ge=0.0)
    # FIX-Gateway-like freshness: a state field older than this is OLD.
    state_ttl_s: float = Field(default=0.5, gt=0.0)
    initial: InitialConditions
    pilot: PilotGains = PilotGains()

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        if not self.vs_kt < self.vne_kt:
            raise ValueError(f"vs_kt ({self.vs_kt}) must be below vne_kt ({self.vne_kt})")
        if not self.vs_inverted_kt < self.vne_kt:
            raise ValueError("vs_inverted_kt must be below vne_kt")
        if not self.min_flying_ias_kt < self.vs_kt:
            raise ValueError("min_flying_ias_kt must be below vs_kt (it marks the ground)")
        if not self.pitch_min_deg < 0.0 < self.pitch_max_deg:
            raise ValueError("need pitch_min_deg < 0 < pitch_max_deg")
        if not self.vs_kt < self.initial.ias_kt < self.vne_kt:
            raise ValueError("initial.ias_kt must lie between vs_kt and vne_kt")
        return self


def load_aircraft(name: str = DEFAULT_AIRCRAFT) -> AircraftConfig:
    """Load ``config/aircraft/<name>.yaml`` (or a path to a YAML file).

    Raises ConfigError naming the file, key and reason.
    """
    return load_model(config_path("aircraft", name), AircraftConfig)
