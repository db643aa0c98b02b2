"""The TCU link's counters (``tactile-hil status`` shows them under ``link.stats``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from tactile_hil.tcu import protocol as p


@dataclass(slots=True)
class TcuLinkStats:
    """Counters of the link. ``TcuLink.stats`` hands out a copy (a snapshot)."""

    frames_sent: int = 0
    commands_sent: int = 0
    heartbeats_sent: int = 0
    hellos_sent: int = 0  # the only frames a port gets until it is identified
    arms_sent: int = 0
    params_sent: int = 0
    skipped_periods: int = 0  # write backlog: nothing sent this period
    pass_periods: int = 0  # periods sent in or right after the daemon's pass, not by the task
    withheld_periods: int = 0  # armed device, no fresh frame: nothing sent (§5 watchdog)
    frames_acked: int = 0  # CMD_ALL frames whose seq came back as a TELEM ack_seq
    telemetry_received: int = 0
    bad_version: int = 0  # TELEM with an unknown proto_version (never armed)
    idents_refused: int = 0  # IDENT with another nonce, version or tactor count
    telemetry_unidentified: int = 0  # TELEM before the port was identified: not used
    telemetry_implausible: int = 0  # TELEM with a drive or speed no motor has: not used
    connect_failures: int = 0  # opens of the port that failed (refused, missing)
    last_connect_error: str = ""
    device_board: int | None = None  # of the last IDENT accepted (protocol §2 board ids)
    device_id: int | None = None
    device_resets: int = 0
    stale_events: int = 0
    reconnects: int = 0
    last_cmd_seq: int | None = None
    ack_latency_s: float | None = None  # last CMD_ALL sent -> TELEM acknowledging it
    decoder: p.DecoderStats = field(default_factory=p.DecoderStats)
