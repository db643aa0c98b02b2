"""Pure decisions of the TCU link, functions of the state and ``now_s`` (loop clock, s).

Kept apart from the asyncio adapter so that every rule is tested with time passed in.
"""

from __future__ import annotations

import enum

from tactile_hil.model import NUM_TACTORS, TactorCommand
from tactile_hil.tcu import protocol as p


class LinkState(enum.Enum):
    DOWN = "down"  # no port open (waiting to retry, or closed)
    CONNECTING = "connecting"  # opening, or open without valid telemetry yet
    UP = "up"  # valid telemetry within stale_after_s
    STALE = "stale"  # port open, telemetry silent for longer than stale_after_s


class Send(enum.Enum):
    COMMAND = "command"
    HEARTBEAT = "heartbeat"
    NOTHING = "nothing"


def link_state(
    port_open: bool, last_telem_s: float | None, now_s: float, stale_after_s: float
) -> LinkState:
    if not port_open:
        return LinkState.DOWN
    if last_telem_s is None:
        return LinkState.CONNECTING
    return LinkState.UP if now_s - last_telem_s <= stale_after_s else LinkState.STALE


def next_backoff_s(previous_s: float | None, min_s: float, max_s: float) -> float:
    """Delay before the next open attempt: min_s, then doubling, capped at max_s."""
    return min_s if previous_s is None else min(max_s, previous_s * 2.0)


def frame_fresh(submitted_s: float | None, now_s: float, max_age_s: float) -> bool:
    return submitted_s is not None and now_s - submitted_s <= max_age_s


def what_to_send(fresh: bool, ever_submitted: bool, device_armed: bool) -> Send:
    """The newest frame while it is fresh; a heartbeat while there is nothing to show.

    Once frames were flowing and stop (the loop computing them stalled), an armed device
    gets nothing: its watchdog then plays "display lost" and trips (docs/protocol.md §5),
    instead of a heartbeat keeping an old command running as if all were well.
    """
    if fresh:
        return Send.COMMAND
    if ever_submitted and device_armed:
        return Send.NOTHING
    return Send.HEARTBEAT


def arm_due(
    *,
    now_s: float,
    want_armed: bool,
    fresh: bool,
    telem: p.Telem | None,
    telem_rx_s: float | None,
    stale_after_s: float,
    last_arm_s: float | None,
    retry_s: float,
) -> bool:
    """Whether to send ARM now, with ``telem.trip_count`` as the token.

    Only from fresh, known-version telemetry that shows the device disarmed, only while
    frames flow, and at most once per ``retry_s`` and per telemetry received since the last
    ARM (the token must come from telemetry sent after any trip, §5).
    """
    if not want_armed or not fresh or telem is None or telem_rx_s is None:
        return False
    if telem.proto_version != p.PROTO_VERSION or telem.state & p.STATE_ARMED:
        return False
    if now_s - telem_rx_s > stale_after_s:
        return False
    return last_arm_s is None or (telem_rx_s > last_arm_s and now_s - last_arm_s >= retry_s)


def ident_problem(msg: p.Ident, nonce: int) -> str | None:
    """Why ``msg`` does not identify a TCU answering this connection's HELLO, or None.

    The nonce rules out an echo and an answer to an earlier connection's HELLO (still in a
    radio buffer); version and tactor count rule out a TCU this host cannot drive (§4).
    """
    if msg.nonce != nonce:
        return "nonce"
    if msg.proto_version != p.PROTO_VERSION:
        return "version"
    if msg.tactors != NUM_TACTORS:
        return "tactors"
    return None


def log_due(last_logged_s: float | None, now_s: float, every_s: float) -> bool:
    """Whether a repeating failure is logged now: its first time, then once per ``every_s``."""
    return last_logged_s is None or now_s - last_logged_s >= every_s


def device_reset(previous: p.Telem | None, current: p.Telem) -> bool:
    """The device restarted between two telemetry frames (its clock went back, not wrapped)."""
    if previous is None:
        return False
    back_ms = (previous.device_ms - current.device_ms) & 0xFFFFFFFF
    # A forward step of up to ~24 days reads as a huge "back" value after the wrap.
    return 0 < back_ms < 0x80000000


def reopen_due(
    last_telem_s: float | None, opened_s: float, now_s: float, reopen_after_s: float | None
) -> bool:
    """Close and reopen a port that has carried no telemetry for ``reopen_after_s``."""
    if reopen_after_s is None:
        return False
    since = opened_s if last_telem_s is None else max(last_telem_s, opened_s)
    return now_s - since > reopen_after_s


# A frequency change below this is not worth an early frame: the skin tells vibration
# frequencies apart only some 20-30 % apart, and the next periodic frame carries it anyway.
CHANGE_FREQ_HZ = 5.0


def command_changed(sent: tuple[TactorCommand, ...] | None, new: tuple[TactorCommand, ...]) -> bool:
    """Whether ``new`` shows something else than the last command ``sent``: another tactor
    on or off, another rhythm, or a frequency moved by more than CHANGE_FREQ_HZ."""
    if sent is None:
        return True
    for a, b in zip(sent, new, strict=True):
        if a is b:
            continue  # the same command (OFF, or one kept by the pattern): most tactors
        if a.active != b.active or a.on_ms != b.on_ms or a.off_ms != b.off_ms:
            return True
        if abs(a.frequency_hz - b.frequency_hz) > CHANGE_FREQ_HZ:
            return True
    return False
