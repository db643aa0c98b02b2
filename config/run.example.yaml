# Run settings for `tactile-hil run --config FILE` (and `start`, and the systemd units).
# Every key, its unit and its default; all are optional. Precedence: command line >
# environment (TACTILE_HIL_<KEY>, e.g. TACTILE_HIL_SPEED=4) > this file > defaults.
# A typo or a bad value stops the program with the file, the key and the reason.

source: jsbsim          # jsbsim | xplane | jsbsim+xplane (docs/design.md, modes)
aircraft: c172p         # config/aircraft/NAME.yaml or a path to one; auto (source xplane,
                        # its default there): the file matching X-Plane's aircraft
scenario: paper         # config/scenarios/NAME.yaml (JSBSim sources only)
speed: 1.0              # simulated s per wall s, (0, 1000] (JSBSim sources only)
pilot: scripted         # scripted: the scenario flies | joystick: a game controller (source jsbsim)
joystick_map: generic   # config/controllers/NAME.yaml: the joystick's axes (docs/joystick.md)

xplane_host: 127.0.0.1  # X-Plane's address; "auto": find it by its BECN beacon
xplane_port: 49000      # X-Plane's receive port, 1..65535
xplane_version: auto    # auto | 11 | 12: which DATA/dataref map (config/xplane/)
xplane_rate_hz: 50      # RREF subscription rate, Hz, 1..200 (X-Plane caps it at its fps)
xplane_mode: rref       # rref: subscribe | data: read X-Plane's Data Output
xplane_bind_port: 0     # data mode: the port X-Plane's Data Output is sent to (0: any)
xplane_source_port: 0   # the port X-Plane sends from (49001 by default); 0: learn it

tcu: fake               # fake | fake-xbee | qemu | a pyserial URL | xbee:URL
tick_rate_hz: 50.0      # logic ticks per simulated s, (0, 500] (JSBSim sources)
tick_cap_hz: 100.0      # at most this many ticks per s of flight, (0, 1000]; the rest coalesce
command_rate_hz: 50.0   # CMD_ALL frames per wall s, (0, 150]; changes go out at once
flc: paper              # config/flc/NAME.yaml
layout: default         # config/layout/NAME.yaml
tactor_model: set-a     # config/tactors/NAME.yaml
sim_stale_s: 0.3        # s without a field's update before it is OLD: "no data" cue, (0, 5]
record_dir: null        # folder for recordings; null: $XDG_STATE_HOME/tactile-hil/runs
live: auto              # auto | on | off: the terminal live view (auto: on a terminal)
web: 127.0.0.1:8765     # the browser view: HOST:PORT ([::1]:PORT for IPv6; port 0: any) or off
web_rate_hz: 20.0       # web updates per s, (0, 50]; each browser gets the newest, older dropped
web_token: null         # the ?token= the view requires; null: none on loopback, else a random one printed at start
