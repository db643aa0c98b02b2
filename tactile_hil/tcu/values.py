"""The TCU protocol's messages to and from the project's values, sans-IO.

A TactileFrame becomes a CMD_ALL in wire units (0.1 Hz, 10 ms counts), a TELEM becomes a
Telemetry in SI units; ``implausible`` says when a TELEM cannot be a real measurement.
"""

from __future__ import annotations

import math

from tactile_hil.model import TactileFrame, TactorCommand, Telemetry
from tactile_hil.tcu import protocol
from tactile_hil.tcu.protocol import (
    DRIVE_UNIT_V,
    FREQ_UNIT_HZ,
    RHYTHM_UNIT_MS,
    SPEED_UNIT_RAD_S,
    STATE_ARMED,
    STATE_TRIPPED,
    CmdAll,
    Telem,
    encode,
)


def _clamp(value: int, hi: int) -> int:
    return 0 if value < 0 else hi if value > hi else value


def _rhythm_counts(ms: int) -> int:
    """10 ms counts; a non-zero time never rounds to 0 (that would mean off or continuous)."""
    if ms <= 0:
        return 0
    return _clamp(max(1, round(ms / RHYTHM_UNIT_MS)), 0xFF)


def command_fields(cmd: TactorCommand) -> tuple[int, int, int]:
    """(freq_dhz, on_10ms, off_10ms) of one tactor; an inactive command is all zeros."""
    if not cmd.active or not math.isfinite(cmd.frequency_hz):
        return 0, 0, 0
    freq = _clamp(max(1, round(cmd.frequency_hz / FREQ_UNIT_HZ)), 0xFFFF)
    return freq, _rhythm_counts(cmd.on_ms), _rhythm_counts(cmd.off_ms)


def command_message(frame: TactileFrame, seq: int) -> CmdAll:
    """The CMD_ALL message for ``frame`` with sequence number ``seq`` (taken mod 256)."""
    freq, on, off = zip(*(command_fields(c) for c in frame.tactors), strict=True)
    return CmdAll(seq & 0xFF, freq, on, off)


def command_body(tactors: tuple[TactorCommand, ...]) -> bytes:
    """The body of the CMD_ALL for ``tactors``, as ``encode(command_message(...))`` carries
    it (protocol.frame gives it its seq and CRC). A frame holds a few commands (OFF, the
    one shown, an alert), each many times: each is converted once."""
    distinct = dict(zip(map(id, tactors), tactors, strict=True))
    parts = {key: protocol.pack_tactor(*command_fields(cmd)) for key, cmd in distinct.items()}
    return protocol.command_body(map(parts.__getitem__, map(id, tactors)))


def encode_command(frame: TactileFrame, seq: int) -> bytes:
    """Wire bytes of the CMD_ALL for ``frame`` (docs/protocol.md §2)."""
    return encode(command_message(frame, seq))


# What a TELEM can carry from a real motor: the drive never exceeds the 5 V supply (the
# encoding's 250 counts), and no ERM of this display spins near 4000 rad/s (set A reaches
# ~1770 at 5 V). A value beyond is a broken or lying device, not a measurement.
MAX_DRIVE_COUNTS = 250
MAX_SPEED_RAD_S = 4000.0


def implausible(msg: Telem) -> str | None:
    """Why ``msg`` cannot be a real measurement (the field named), or None."""
    if max(msg.drive_20mv) > MAX_DRIVE_COUNTS:
        return "drive_v"
    if max(msg.speed_drad_s) * SPEED_UNIT_RAD_S > MAX_SPEED_RAD_S:
        return "speeds_rad_s"
    return None


def telemetry_from_message(msg: Telem) -> Telemetry:
    """Telemetry in SI units: speeds in rad/s, drive in volts."""
    return Telemetry(
        device_ms=msg.device_ms,
        ack_seq=msg.ack_seq,
        armed=bool(msg.state & STATE_ARMED),
        watchdog_tripped=bool(msg.state & STATE_TRIPPED),
        trip_count=msg.trip_count,
        speeds_rad_s=tuple(map(SPEED_UNIT_RAD_S.__mul__, msg.speed_drad_s)),
        drive_v=tuple(map(DRIVE_UNIT_V.__mul__, msg.drive_20mv)),
        fault_mask=msg.fault_mask,
        rx_frames=msg.rx_frames,
        rx_errors=msg.rx_errors,
    )


def speed_counts(speed_rad_s: float) -> int:
    """TELEM speed field for a measured speed; magnitude, clamped to u16."""
    if not math.isfinite(speed_rad_s):
        return 0
    return _clamp(round(abs(speed_rad_s) / SPEED_UNIT_RAD_S), 0xFFFF)


def drive_counts(drive_v: float) -> int:
    """TELEM drive field for a drive voltage, clamped to 0..250 (0..5 V)."""
    if not math.isfinite(drive_v):
        return 0
    return _clamp(round(drive_v / DRIVE_UNIT_V), 250)
