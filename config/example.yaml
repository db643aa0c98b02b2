# Annotated example of an aircraft file (config/aircraft/<name>.yaml), with every key.
# Keys marked "required" have no default; the others show their default value.
# Speeds are indicated airspeeds in knots, heights in metres, angles in degrees.
# Load it like any aircraft: `--aircraft config/example.yaml`. Unknown keys are errors.
# Equations: paper section 4.1 (eq 11-15); docs/aircraft.md explains each limit.

name: example                 # required: shown in logs and records
# --aircraft auto (--source xplane) picks the file whose list names X-Plane's aircraft:
# ICAO type codes (C172) or globs on the .acf file's name (Cessna_172*.acf); default none.
match: []
jsbsim_model: c172p           # required: a folder under jsbsim.get_default_root_dir()/aircraft
description: ""               # free text

# --- Speeds and load factors (the V-n diagram and eq 12-14) ---
vne_kt: 158                   # required, > 0: never-exceed speed, V_lim,U of eq 13
vs_kt: 48                     # required, > 0, < vne_kt: 1 g clean stall speed, V_lim,L of eq 14
vs_inverted_kt: 60            # required, > 0: -1 g stall speed: n_min(V) = -(V/vs_inverted)^2
n_pos_g: 3.8                  # required, > 1: positive limit load factor (V-n: min(n_pos, (V/V_s)^2))
n_neg_g: -1.52                # required, < 0: negative limit load factor
k_per_s: 0.07                 # required, > 0, 1/s: eq 12, dV/dt_lim = k (V_lim - V)

# --- Attitude limits (paper: theta in [-10, +20] deg, |phi| <= 60 deg) ---
pitch_max_deg: 20.0           # > 0
pitch_min_deg: -10.0          # < 0
bank_max_deg: 60.0            # in (0, 180]: the overall bank limit
bank_height:                  # eq 15: bank limit against height above terrain
  wings_level_at_or_below_m: 2.0   # >= 0: at or below this, wings level is imposed
  ramp_height_m: 13.0              # > 0: ... then +ramp_bank_deg per ramp_height_m (20 deg at 15 m)
  ramp_bank_deg: 20.0              # > 0
  wings_level_tolerance_deg: 2.0   # > 0: "wings level" means |bank| within this

# --- Proximity: 0 until the value is within `band` of its limit, rising linearly to 1 at it ---
bands:
  gamma_deg: 6.0              # > 0: gamma limits (eq 13-14)
  pitch_deg: 5.0              # > 0: pitch limits
  bank_deg: 10.0              # > 0: bank limits (capped at the limit itself)
  nz_g: 0.5                   # > 0: load-factor limits

# --- Ground guard: gamma (eq 13-14) and V-n limits do not bind on the ground ---
min_flying_ias_kt: 25         # required, > 0, < vs_kt: below this IAS the aircraft is on the ground
ground_agl_m: 2.0             # >= 0: at or below this height above terrain, likewise

# --- Freshness (FIX-Gateway-like): a state field older than this is OLD: no cue from it ---
state_ttl_s: 0.5              # > 0, s

# --- Where the JSBSim flight starts: trimmed, wings level, gamma 0 (scenarios may override) ---
initial:
  alt_msl_m: 1500.0           # > 0, m
  terrain_elevation_m: 0.0    # >= -500, m: flat terrain at this elevation
  ias_kt: 100                 # required, between vs_kt and vne_kt: JSBSim must be able to trim here
  heading_deg: 0.0            # [0, 360), true
  lat_deg: 47.0               # [-89, 89]
  lon_deg: -122.0             # [-180, 180]
  throttle: 0.7               # [0, 1]: first guess; JSBSim's trim sets the real value

# --- Gains of the scripted pilot (tactile_hil/sim/pilot.py); stick in [-1, 1], throttle [0, 1] ---
pilot:
  nz_kp_per_g: 0.25           # elevator per g of load-factor error
  nz_ki_per_g_s: 0.5          # elevator per g*s (integral)
  q_kd_per_dps: 0.02          # elevator per deg/s of pitch rate (damping)
  gamma_k_per_s: 0.6          # commanded flight-path rate per deg of flight-path error, 1/s
  height_k_deg_per_m: 0.2     # flight-path command per metre of height error (height hold)
  nz_cmd_min_g: -0.5          # the pilot's own load-factor range when flying gamma
  nz_cmd_max_g: 2.5
  bank_kp_per_deg: 0.03       # aileron per deg of bank error
  p_kd_per_dps: 0.01          # aileron per deg/s of roll rate (damping)
  bank_ki_per_deg_s: 0.005    # aileron per deg*s (integral)
  heading_k_deg_per_deg: 1.5  # bank command per deg of track error (heading mode)
  heading_max_bank_deg: 30.0  # bank used at most in heading mode
  speed_kp_per_kt: 0.05       # throttle per kt of IAS error
  speed_ki_per_kt_s: 0.01     # throttle per kt*s (integral)
  beta_k_per_deg: 0.05        # rudder per deg of sideslip (turn coordination)
