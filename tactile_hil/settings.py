"""Run-time settings of the daemon: command line > environment > file > defaults.

The file is YAML (``--config FILE``) with the keys of :class:`RunSettings`; the environment
uses ``TACTILE_HIL_<KEY>`` in upper case (``TACTILE_HIL_SPEED=4``). Aircraft, scenario, FLC,
layout and tactor model are named here and loaded from their own files under config/.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, ValidationInfo, field_validator

from tactile_hil.config.aircraft import AUTO, DEFAULT_AIRCRAFT
from tactile_hil.config.loader import StrictModel, describe_validation_error, load_model
from tactile_hil.errors import ConfigError
from tactile_hil.tcu.address import check_spec
from tactile_hil.web.address import check_token, parse_web

Source = Literal["jsbsim", "xplane", "jsbsim+xplane"]


class RunSettings(StrictModel):
    """Everything ``tactile-hil run`` needs besides the per-kind config files."""

    source: Source = "jsbsim"
    # A file under config/aircraft/, or "auto" (source xplane only, and its default when
    # resolve_settings merges the sources): the file whose match: names X-Plane's aircraft.
    aircraft: str = DEFAULT_AIRCRAFT
    scenario: str = "paper"
    # Who flies JSBSim: the scenario's scripted pilot, or a game controller through SDL2
    # (mapped by config/controllers/<joystick_map>.yaml; the scenario then only gives the start).
    pilot: Literal["scripted", "joystick"] = "scripted"
    joystick_map: str = "generic"
    # Simulated seconds per wall second (JSBSim source only; X-Plane runs at its own pace).
    speed: float = Field(default=1.0, gt=0.0, le=1000.0)
    xplane_host: str = "127.0.0.1"
    xplane_port: int = Field(default=49000, ge=1, le=65535)
    xplane_version: Literal["auto", "11", "12"] = "auto"
    # RREF subscription rate; X-Plane sends at most one reply per frame it draws.
    xplane_rate_hz: int = Field(default=50, ge=1, le=200)
    # "rref": subscribe (default); "data": read X-Plane's Data Output sent to xplane_bind_port.
    xplane_mode: Literal["rref", "data"] = "rref"
    xplane_bind_port: int = Field(default=0, ge=0, le=65535, validate_default=True)
    # The port X-Plane sends from (49001 by default); 0: learnt from its first reply.
    xplane_source_port: int = Field(default=0, ge=0, le=65535)
    # "fake": the fake TCU on a pty; "fake-xbee": the same behind an emulated XBee pair;
    # "qemu": the firmware under QEMU; else a pyserial URL, or "xbee:URL" for an XBee module;
    # "?api=1" after either XBee spec picks API mode 1 (default 2).
    tcu: str = "fake"
    # Logic ticks per simulated second (JSBSim itself runs at 120 Hz).
    tick_rate_hz: float = Field(default=50.0, gt=0.0, le=500.0)
    # At most this many logic ticks (and recorded rows) per second of flight, whatever the
    # input rate: states in between coalesce in the latest-value slot and are counted.
    tick_cap_hz: float = Field(default=100.0, gt=0.0, le=1000.0)
    # CMD_ALL frames per wall second: 115200 baud carries at most 160 (docs/protocol.md).
    command_rate_hz: float = Field(default=50.0, gt=0.0, le=150.0)
    flc: str = "paper"
    layout: str = "default"
    tactor_model: str = "set-a"
    # A stream silent for longer than this marks the sim stale and shows the "no data" cue.
    sim_stale_s: float = Field(default=0.3, gt=0.0, le=5.0)
    record_dir: Path | None = None  # None: the state folder's runs/ (see lifecycle.py)
    live: Literal["auto", "on", "off"] = "auto"
    # The web view (docs/web.md): HOST:PORT or "off". Bound to a non-loopback address it
    # requires web_token, or a random one printed at start.
    web: str = "127.0.0.1:8765"
    web_rate_hz: float = Field(default=20.0, gt=0.0, le=50.0)
    web_token: str | None = None

    @field_validator("web")
    @classmethod
    def _web_address(cls, value: str) -> str:
        parse_web(value)  # ValueError: pydantic reports it against the key
        return value

    @field_validator("aircraft")
    @classmethod
    def _auto_needs_xplane(cls, value: str, info: ValidationInfo) -> str:
        if value == AUTO and info.data.get("source") != "xplane":
            raise ValueError("auto needs source xplane: X-Plane names the aircraft it flies")
        return value

    @field_validator("xplane_mode")
    @classmethod
    def _auto_needs_rref(cls, mode: str, info: ValidationInfo) -> str:
        if mode == "data" and info.data.get("aircraft") == AUTO:
            raise ValueError("DATA output does not name the aircraft: name it with aircraft")
        return mode

    @field_validator("tcu")
    @classmethod
    def _tcu_spec(cls, value: str) -> str:
        return check_spec(value)  # ValueError: a bad XBee API mode

    @field_validator("web_token")
    @classmethod
    def _web_token(cls, value: str | None) -> str | None:
        check_token(value)
        return value

    @field_validator("pilot")
    @classmethod
    def _joystick_flies_jsbsim(cls, value: str, info: ValidationInfo) -> str:
        if value == "joystick" and info.data.get("source") != "jsbsim":
            raise ValueError("a joystick pilot flies JSBSim only: use source jsbsim")
        return value

    @field_validator("xplane_bind_port")
    @classmethod
    def _data_needs_a_port(cls, port: int, info: ValidationInfo) -> int:
        if port == 0 and info.data.get("xplane_mode") == "data":
            raise ValueError("xplane_mode data needs the port set in X-Plane's Data Output")
        return port


ENV_PREFIX = "TACTILE_HIL_"


def _from_env(environ: Mapping[str, str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for name in RunSettings.model_fields:
        value = environ.get(ENV_PREFIX + name.upper())
        if value is not None:
            out[name] = value
    return out


def resolve_settings(
    cli: Mapping[str, Any],
    config_file: Path | None = None,
    environ: Mapping[str, str] | None = None,
) -> RunSettings:
    """Merge the sources by precedence; raises ConfigError naming the source and the key."""
    file_values: dict[str, Any] = {}
    if config_file is not None:
        file_values = load_model(config_file, RunSettings).model_dump(exclude_unset=True)
    env_values = _from_env(os.environ if environ is None else environ)
    merged = {**file_values, **env_values, **{k: v for k, v in cli.items() if v is not None}}
    if (
        "aircraft" not in merged
        and merged.get("source") == "xplane"
        and merged.get("xplane_mode") != "data"
    ):
        merged["aircraft"] = AUTO  # X-Plane names its aircraft; JSBSim's default is c172p
    try:
        return RunSettings.model_validate(merged)
    except ValidationError as exc:
        key, reason = describe_validation_error(exc)
        origin = (
            "command line"
            if key in cli and cli[key] is not None
            else f"environment {ENV_PREFIX}{key.upper()}"
            if key in env_values
            else str(config_file)
            if key in file_values
            else "run settings"  # a default that another setting rules out
        )
        raise ConfigError(origin, key, reason) from exc


def add_run_options(p: argparse.ArgumentParser) -> None:
    """The options of ``run`` and ``start``: one per RunSettings key, unset by default."""
    p.add_argument("--config", default=None, help="YAML file of run settings")
    p.add_argument("--source", choices=["jsbsim", "xplane", "jsbsim+xplane"], default=None)
    p.add_argument(
        "--aircraft",
        default=None,
        help="config/aircraft/NAME.yaml, or auto: the file matching X-Plane's aircraft "
        "(default: auto with --source xplane, else c172p)",
    )
    p.add_argument("--scenario", default=None, help="config/scenarios/NAME.yaml (default paper)")
    p.add_argument("--pilot", choices=["scripted", "joystick"], default=None)
    p.add_argument(
        "--joystick-map",
        dest="joystick_map",
        default=None,
        help="--pilot joystick: config/controllers/NAME.yaml (default generic)",
    )
    p.add_argument("--speed", type=float, default=None, help="simulated s per wall s")
    p.add_argument("--xplane-host", dest="xplane_host", default=None)
    p.add_argument("--xplane-port", dest="xplane_port", type=int, default=None)
    p.add_argument("--xplane-version", dest="xplane_version", default=None)
    p.add_argument("--xplane-rate-hz", dest="xplane_rate_hz", type=int, default=None)
    p.add_argument("--xplane-mode", dest="xplane_mode", choices=["rref", "data"], default=None)
    p.add_argument("--xplane-bind-port", dest="xplane_bind_port", type=int, default=None)
    p.add_argument("--xplane-source-port", dest="xplane_source_port", type=int, default=None)
    p.add_argument(
        "--tcu", default=None, help="fake | fake-xbee[?api=1] | qemu | URL | xbee:URL[?api=1]"
    )
    p.add_argument("--tick-rate-hz", dest="tick_rate_hz", type=float, default=None)
    p.add_argument("--command-rate-hz", dest="command_rate_hz", type=float, default=None)
    p.add_argument("--tick-cap-hz", dest="tick_cap_hz", type=float, default=None)
    p.add_argument("--record-dir", dest="record_dir", default=None)
    p.add_argument("--live", choices=["auto", "on", "off"], default=None)
    p.add_argument("--web", default=None, help="web view HOST:PORT or off (127.0.0.1:8765)")
    p.add_argument("--web-rate-hz", dest="web_rate_hz", type=float, default=None)
    p.add_argument("--web-token", dest="web_token", default=None)
    p.add_argument("--log-level", dest="log_level", default="info")


def _cli_values(args: argparse.Namespace) -> dict[str, Any]:
    return {name: getattr(args, name, None) for name in RunSettings.model_fields}


def loader_from_args(args: argparse.Namespace) -> Callable[[], RunSettings]:
    """Re-reads the file and the environment at each call (SIGHUP reload), same CLI."""
    cli = _cli_values(args)
    config = Path(args.config).resolve() if getattr(args, "config", None) else None
    return lambda: resolve_settings(cli, config)


def run_argv(args: argparse.Namespace) -> list[str]:
    """The ``run`` options that reproduce ``args`` (for ``start`` to hand to its child)."""
    out: list[str] = []
    if getattr(args, "config", None):
        out += ["--config", str(Path(args.config).resolve())]
    for name, value in _cli_values(args).items():
        if value is not None:
            out += [f"--{name.replace('_', '-')}", str(value)]
    if getattr(args, "log_level", "info") != "info":
        out += ["--log-level", args.log_level]
    return out
