"""JSBSim as the flight model, flown by the scripted pilot or by a human's stick.

:class:`JsbsimFlight` owns one ``jsbsim.FGFDMExec``. It starts trimmed at the aircraft's
initial conditions (and the scenario's overrides), and each :meth:`JsbsimFlight.step`
runs the pilot and one JSBSim integration step. Nothing here sleeps or reads a clock:
the caller paces it (real time, ``--speed N`` or as fast as possible).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import jsbsim

from tactile_hil.config.aircraft import AircraftConfig
from tactile_hil.errors import ConfigError
from tactile_hil.model import AircraftState, PilotInput, screen
from tactile_hil.sim.pilot import PilotMemory, PilotSensors, Steer, fly
from tactile_hil.sim.scenario import Scenario
from tactile_hil.units import FPS_TO_MPS, FT_TO_M

# Every float field of AircraftState that this source fills (all of them): each is
# stamped with the caller's time at every sample, since JSBSim data is always fresh.
STATE_FIELDS = (
    "lat_deg",
    "lon_deg",
    "alt_msl_m",
    "alt_agl_m",
    "v_north_mps",
    "v_east_mps",
    "v_down_mps",
    "ias_kt",
    "tas_kt",
    "pitch_deg",
    "roll_deg",
    "heading_true_deg",
    "alpha_deg",
    "beta_deg",
    "nx_g",
    "ny_g",
    "nz_g",
    "a_north_mps2",
    "a_east_mps2",
    "a_down_mps2",
)


def quiet_fdm() -> jsbsim.FGFDMExec:
    # JSBSim prints its banner and model report through its own debug level, which must
    # be zero before the first FGFDMExec exists; set_debug_level covers later instances.
    jsbsim.FGJSBBase().debug_lvl = 0  # type: ignore[no-untyped-call]
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    return fdm


def _trimmed_start(
    fdm: jsbsim.FGFDMExec, aircraft: AircraftConfig, scenario: Scenario, where: str
) -> float:
    """Set the initial conditions of ``scenario`` on ``aircraft``, start the engines and
    trim; the initial IAS (kt). Raises ConfigError if JSBSim cannot trim there."""
    init = aircraft.initial
    start = scenario.start
    ias_kt = init.ias_kt * (start.ias_ratio or 1.0)
    alt_msl_m = init.terrain_elevation_m + start.alt_agl_m if start.alt_agl_m else init.alt_msl_m
    # Position first: JSBSim re-derives the airspeed from the held true airspeed when
    # the position or altitude changes, so the calibrated airspeed is set last.
    fdm["ic/lat-geod-deg"] = init.lat_deg
    fdm["ic/long-gc-deg"] = init.lon_deg
    fdm["ic/terrain-elevation-ft"] = init.terrain_elevation_m / FT_TO_M
    fdm["ic/h-sl-ft"] = alt_msl_m / FT_TO_M
    fdm["ic/psi-true-deg"] = init.heading_deg
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/vc-kts"] = ias_kt
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1  # all engines running
    for i in range(max(1, int(fdm.get_propulsion().get_num_engines()))):
        fdm[f"fcs/mixture-cmd-norm[{i}]"] = 1.0
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = init.throttle
    # A failed trim is the one thing JSBSim prints whatever its debug level (a line
    # naming the axis it could not trim); the ConfigError below says what to change.
    try:
        fdm["simulation/do_simple_trim"] = 1  # full trim: all six accelerations zeroed
    except jsbsim.TrimFailureError as exc:
        raise ConfigError(
            where,
            "initial",
            f"JSBSim cannot trim {aircraft.jsbsim_model} at {ias_kt:.0f} kt, "
            f"{alt_msl_m:.0f} m: choose another initial ias_kt or altitude",
        ) from exc
    return ias_kt


class JsbsimFlight:
    """One JSBSim flight of ``aircraft`` along ``scenario``, stepped at ``dt_s``.

    ``properties`` are JSBSim properties set after the model loads and before the trim
    (mass, wind, turbulence, the random seed of the turbulence); ``steer`` lets a pilot
    model rewrite the scripted channels (tactile_hil.sim.pilot.Steer).
    Raises ConfigError if the model cannot be loaded or JSBSim cannot trim it at the
    initial conditions.
    """

    def __init__(
        self,
        aircraft: AircraftConfig,
        scenario: Scenario,
        *,
        dt_s: float = 1.0 / 120.0,
        properties: Mapping[str, float] | None = None,
        steer: Steer | None = None,
    ) -> None:
        self.aircraft = aircraft
        self.scenario = scenario
        self.dt_s = dt_s
        self._fdm = quiet_fdm()
        where = f"config/aircraft/{aircraft.name}.yaml"
        if not self._fdm.load_model(aircraft.jsbsim_model):
            raise ConfigError(
                where, "jsbsim_model", f"JSBSim has no model {aircraft.jsbsim_model!r}"
            )
        self._fdm.set_dt(dt_s)
        for name, value in (properties or {}).items():
            self._fdm[name] = value
        self._steer = steer
        fdm = self._fdm
        self.initial_ias_kt = _trimmed_start(fdm, aircraft, scenario, where)
        self._engines = max(1, int(fdm.get_propulsion().get_num_engines()))
        self._t0_s = float(fdm["simulation/sim-time-sec"])
        self._memory = PilotMemory(throttle_int=float(fdm["fcs/throttle-cmd-norm"]))
        self._human: PilotInput | None = None
        self._last_controls = self._read_controls()
        # The controls the trim found: what a joystick pilot's controls hold at unplugged.
        self.trim = self._last_controls
        self._v_prev = self._velocity_ned()
        self._a_ned = (0.0, 0.0, 0.0)
        self.steps = 0
        self.rejected_values = 0  # state values not plausible (model.PLAUSIBLE): BAD fields

    @property
    def sim_time_s(self) -> float:
        """Scenario time: seconds of simulated flight since the trimmed start."""
        return float(self._fdm["simulation/sim-time-sec"]) - self._t0_s

    @property
    def done(self) -> bool:
        """True once the scenario's duration has been flown (step() still works after)."""
        return self.sim_time_s >= self.scenario.duration_s

    @property
    def controls(self) -> PilotInput:
        """The controls applied at the last step (pilot convention, see PilotInput)."""
        return self._last_controls

    def set_pilot_input(self, controls: PilotInput | None) -> None:
        """Fly with a human's controls (e.g. read from X-Plane), or None to hand back to
        the scripted pilot, which picks up from the current attitude without a jump."""
        if controls is None and self._human is not None:
            h = self._human
            self._memory = PilotMemory(
                elevator_int=h.elevator,
                aileron_int=max(-0.5, min(0.5, h.aileron)),
                throttle_int=h.throttle,
            )
        self._human = controls

    def step(self) -> None:
        """Run the pilot (or apply the human's controls) and one JSBSim step of dt_s."""
        if self._human is not None:
            controls = self._human
        else:
            controls, self._memory = fly(
                self.scenario,
                self.aircraft.pilot,
                self.initial_ias_kt,
                self._sensors(),
                self._memory,
                self.sim_time_s,
                self._steer,
            )
        self._apply(controls)
        self._fdm.run()
        self.steps += 1
        v = self._velocity_ned()
        # NED acceleration relative to the ground, by differencing over the exact step.
        self._a_ned = tuple((b - a) / self.dt_s for a, b in zip(self._v_prev, v, strict=True))  # type: ignore[assignment]
        self._v_prev = v

    def state(self, now_s: float) -> AircraftState:
        """The current state, every field stamped with the caller's time ``now_s``."""
        f = self._fdm
        vn, ve, vd = self._v_prev
        an, ae, ad = self._a_ned
        values = {
            "lat_deg": f["position/lat-geod-deg"],
            "lon_deg": f["position/long-gc-deg"],
            "alt_msl_m": f["position/geod-alt-ft"] * FT_TO_M,
            "alt_agl_m": f["position/h-agl-ft"] * FT_TO_M,
            "v_north_mps": vn,
            "v_east_mps": ve,
            "v_down_mps": vd,
            "ias_kt": f["velocities/vc-kts"],
            "tas_kt": f["velocities/vtrue-kts"],
            "pitch_deg": f["attitude/theta-deg"],
            "roll_deg": f["attitude/phi-deg"],
            "heading_true_deg": f["attitude/psi-deg"] % 360.0,
            "alpha_deg": f["aero/alpha-deg"],
            "beta_deg": f["aero/beta-deg"],
            # JSBSim's Nx/Ny/Nz are body specific forces in g with Nz = +1 level.
            "nx_g": f["accelerations/Nx"],
            "ny_g": f["accelerations/Ny"],
            "nz_g": f["accelerations/Nz"],
            "a_north_mps2": an,
            "a_east_mps2": ae,
            "a_down_mps2": ad,
        }
        # A diverged model gives NaN or absurd numbers: those fields are BAD, stored as NaN.
        clean, bad = screen({k: float(v) for k, v in values.items()})
        self.rejected_values += len(bad)
        return AircraftState(
            t_s=self.sim_time_s,
            stamp_s={name: now_s for name in STATE_FIELDS},
            bad=bad,
            **clean,
        )

    def _velocity_ned(self) -> tuple[float, float, float]:
        f = self._fdm
        return (
            f["velocities/v-north-fps"] * FPS_TO_MPS,
            f["velocities/v-east-fps"] * FPS_TO_MPS,
            f["velocities/v-down-fps"] * FPS_TO_MPS,
        )

    def _sensors(self) -> PilotSensors:
        f = self._fdm
        vn, ve, vd = self._v_prev
        return PilotSensors(
            gamma_deg=math.degrees(math.atan2(-vd, math.hypot(vn, ve))),
            height_agl_m=f["position/h-agl-ft"] * FT_TO_M,
            track_deg=math.degrees(math.atan2(ve, vn)) % 360.0,
            bank_deg=f["attitude/phi-deg"],
            ias_kt=f["velocities/vc-kts"],
            tas_kt=f["velocities/vtrue-kts"],
            nz_g=f["accelerations/Nz"],
            p_dps=math.degrees(f["velocities/p-rad_sec"]),
            q_dps=math.degrees(f["velocities/q-rad_sec"]),
            beta_deg=f["aero/beta-deg"],
        )

    def _apply(self, c: PilotInput) -> None:
        # JSBSim's stick convention: elevator +1 is stick forward (nose down) and rudder +1
        # yaws left (both measured on c172p and f16); PilotInput has +1 back / right pedal.
        f = self._fdm
        f["fcs/elevator-cmd-norm"] = -c.elevator
        f["fcs/aileron-cmd-norm"] = c.aileron
        f["fcs/rudder-cmd-norm"] = -c.rudder
        for i in range(self._engines):  # one throttle lever drives every engine
            f[f"fcs/throttle-cmd-norm[{i}]"] = c.throttle
        self._last_controls = c

    def _read_controls(self) -> PilotInput:
        f = self._fdm
        return PilotInput(
            elevator=-f["fcs/elevator-cmd-norm"],
            aileron=f["fcs/aileron-cmd-norm"],
            rudder=-f["fcs/rudder-cmd-norm"],
            throttle=f["fcs/throttle-cmd-norm"],
        )
