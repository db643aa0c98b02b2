"""Where a frame is submitted, paced and written: the link's outbox, pacer and writer.

Pure, ``now_s`` passed in. ``Outbox`` is a latest-value slot (never a queue) holding the
newest TactileFrame; ``Pacer`` keeps the command period and the early send of a changed
frame; ``FrameWriter`` gives every message the next sequence number, writes it and counts it.
"""

from __future__ import annotations

import math

from tactile_hil.model import TactileFrame, TactorCommand
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu import supervision as sv
from tactile_hil.tcu.session import DISARM, DeviceSession
from tactile_hil.tcu.stats import TcuLinkStats
from tactile_hil.tcu.transport import Port
from tactile_hil.tcu.values import command_body


class Outbox:
    """The newest submitted frame, when it came, and the tactors of the last CMD_ALL sent.
    A frame older than ``max_age_s`` is not sent (``fresh``)."""

    def __init__(self, max_age_s: float) -> None:
        self.max_age_s = max_age_s
        self.frame: TactileFrame | None = None
        self.frame_s: float | None = None
        self.sent_tactors: tuple[TactorCommand, ...] | None = None
        self.changed = False  # a frame showing something new waits for an early send

    def submit(self, frame: TactileFrame, now_s: float) -> bool:
        """Replace any frame not yet sent; True if it shows something else than the last
        one sent (supervision.command_changed), so it should go out early."""
        self.frame = frame
        self.frame_s = now_s
        changed = sv.command_changed(self.sent_tactors, frame.tactors)
        self.changed = self.changed or changed
        return changed

    def fresh(self, now_s: float) -> bool:
        return sv.frame_fresh(self.frame_s, now_s, self.max_age_s)


class Pacer:
    """The command period and the link's frame budget.

    The period: a fixed rate without bursts (a late period is skipped, not made up),
    restarted when a changed frame goes out early. A period is sent by whichever comes
    first: a pass of the caller's from a quarter period before it is due (``pass_sends``:
    the period then restarts from the pass), or the link's task a quarter period after
    (``task_due_s``). With states at or above the command rate a pass always comes first,
    so the task never wakes; when they stop, the task keeps the rate. Passes between the
    rate and 4/3 of it are each sent (at most 67 Hz for 50 Hz).

    The budget: frames go out at most one per ``change_gap_s`` on average, with one frame
    of burst (a virtual schedule, ``_budget_s``, that every period moves on by the gap). So
    a changed frame right after a repeat goes at once, where a plain gap since the last
    frame would hold it back up to a gap; only changes that follow each other faster than
    the gap wait. A repeat rate of half the budget or less (50 Hz against a serial line's
    10 ms) always leaves that one frame of burst free. Over XBee the 50 Hz repeats use the
    whole budget (20 ms): a burst spent there comes back only as the repeats slip behind
    the budget's schedule, so a second change soon after a first can wait up to a gap.
    """

    LEAD = 0.25  # of a period: how early a pass may send it, and how late the task does

    def __init__(self, period_s: float, change_gap_s: float) -> None:
        self.period_s = period_s
        self.change_gap_s = change_gap_s
        self.next_s = 0.0
        self._budget_s = -math.inf  # the budget is full again from here on

    def restart(self, now_s: float) -> None:
        self.next_s = now_s

    def next_period(self, now_s: float) -> float:
        """When the next period starts, after one that started at ``now_s``."""
        self.next_s = max(self.next_s + self.period_s, now_s)
        self._budget_s = max(self._budget_s, now_s) + self.change_gap_s
        return self.next_s

    def pass_sends(self, now_s: float, changed: bool) -> bool:
        """A pass at ``now_s`` sends: the budget allows a frame, and its frame changed or
        the period is due within a quarter period."""
        due = now_s >= self.next_s - self.LEAD * self.period_s
        return now_s >= self.early_send_s() and (changed or due)

    def task_due_s(self) -> float:
        return self.next_s + self.LEAD * self.period_s

    def early_send_s(self) -> float:
        """The earliest time the budget allows the next frame."""
        return self._budget_s - self.change_gap_s


# The writer skips a period while this much is still in flight (not taken by the OS, or not
# acknowledged by the remote radio): more would queue stale commands behind each other.
MAX_PENDING_BYTES = 2 * 72
HEARTBEAT = p.Heartbeat(0)  # its seq is the writer's, as for every message written


class FrameWriter:
    """Writes messages with the next sequence number (every frame, any type: protocol §3).

    A command keeps its CMD_ALL body while the tactors stay equal (a repeat of the same
    frame, or of an equal one): such a frame costs only its new seq and CRC
    (protocol.frame), not a message and its encoding.
    """

    def __init__(self, stats: TcuLinkStats) -> None:
        self._stats = stats
        self._seq = 0
        self._cmd_tactors: tuple[TactorCommand, ...] | None = None  # whose body is kept
        self._cmd_body = b""

    def _send(self, port: Port, mtype: int, body: bytes) -> int:
        seq = self._seq
        self._seq = (seq + 1) & 0xFF
        port.write(p.frame(mtype, seq, body))
        self._stats.frames_sent += 1
        return seq

    def write(self, port: Port, msg: p.Message, counter: str) -> int:
        """Write ``msg`` (its seq is ignored) and count it in ``counter`` (a TcuLinkStats
        field); its seq."""
        seq = self._send(port, *p.message_body(msg))
        setattr(self._stats, counter, getattr(self._stats, counter) + 1)
        return seq

    def command(self, port: Port, frame: TactileFrame) -> int:
        """Write the CMD_ALL of ``frame``; its seq."""
        tactors = frame.tactors
        if tactors != self._cmd_tactors:  # equal tactors (often the same objects): same body
            self._cmd_body = command_body(tactors)
            self._cmd_tactors = tactors
        seq = self._send(port, p.T_CMD_ALL, self._cmd_body)
        self._stats.commands_sent += 1
        return seq

    def all_off(self, port: Port) -> int:
        """Outputs off, then disarm: what goes out before a port is closed; the seq of
        the all-off command (the device acknowledges commands, not ARMs)."""
        seq = self.command(port, TactileFrame.all_off(0.0))
        self.write(port, DISARM, "arms_sent")
        return seq

    def period(
        self,
        port: Port,
        now_s: float,
        outbox: Outbox,
        device: DeviceSession,
        params: p.Params | None,
    ) -> None:
        """What one command period sends: PARAMS and ARM when due, then the newest frame
        (``outbox.max_age_s`` old at most), a heartbeat, or nothing (counted)."""
        stats = self._stats
        if port.pending_bytes() > MAX_PENDING_BYTES:
            stats.skipped_periods += 1
            return
        if not device.identified:
            self.write(port, device.hello(), "hellos_sent")
            return
        if device.telem_s is not None and device.params_due and params is not None:
            self.write(port, params, "params_sent")
            device.params_due = False
        fresh = outbox.fresh(now_s)
        arm = device.arm_message(now_s, fresh)
        if arm is not None:
            self.write(port, arm, "arms_sent")
        choice = sv.what_to_send(fresh, outbox.frame is not None, device.device_armed)
        if choice is sv.Send.COMMAND:
            frame = outbox.frame
            assert frame is not None
            seq = self.command(port, frame)
            outbox.sent_tactors = frame.tactors
            device.acks.sent(seq, now_s)
            stats.last_cmd_seq = seq
        elif choice is sv.Send.HEARTBEAT:
            self.write(port, HEARTBEAT, "heartbeats_sent")
        else:
            stats.withheld_periods += 1
