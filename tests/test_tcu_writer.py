"""The link's writer puts on the wire exactly what the codec gives for the full message.

The writer keeps a command's body and gives a repeat only its new seq and CRC; these tests
compare every frame it writes with ``protocol.encode`` of the whole message built from
scratch (``full``), over a sweep of frames and of seqs through the
0xFF -> 0x00 wrap, for commands, repeats, heartbeats, PARAMS, ARM and HELLO.
"""

from __future__ import annotations

import asyncio
import dataclasses
import math
import random

from tactile_hil.model import NUM_TACTORS, OFF, Cue, TactileFrame, TactorCommand
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.session import DeviceSession
from tactile_hil.tcu.stats import TcuLinkStats
from tactile_hil.tcu.values import command_message
from tactile_hil.tcu.writer import FrameWriter, Outbox


def full(frame: TactileFrame, seq: int) -> bytes:
    """The CMD_ALL frame built from scratch: each tactor's fields, the message, encode."""
    return p.encode(command_message(frame, seq))


PARAMS = p.Params(0, controller=3, kp_per_s=41.5, ki_per_s2=0.25, telem_period_ms=20)


class Wire:
    """A port that keeps every write: the bytes the device would get, one write a frame."""

    def __init__(self) -> None:
        self.lost: asyncio.Future[BaseException | None] = asyncio.get_running_loop().create_future()
        self.writes: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.writes.append(data)

    def pending_bytes(self) -> int:
        return 0

    def close(self) -> None:
        self.lost.set_result(None)


def _command(rng: random.Random) -> TactorCommand:
    """A tactor command, odd ones included: off, below one wire unit, clamped, not finite."""
    freq = rng.choice([0.0, -5.0, 0.04, 0.05, 80.0, 150.0, 151.23, 249.96, 7000.0, math.nan,
                       math.inf, rng.uniform(0.0, 300.0)])  # fmt: skip
    on_ms = rng.choice([0, 1, 4, 5, 50, 150, 3000, rng.randrange(0, 1000)])
    off_ms = rng.choice([0, 6, 100, 2550, 2556, rng.randrange(0, 1000)])
    return TactorCommand(freq, on_ms, off_ms)


def _frames(rng: random.Random, n: int) -> list[TactileFrame]:
    """Frames as the logic makes them (OFF and a few commands, each many times), with runs
    of the same frame, of equal frames built anew, and of changes below the wire's units."""
    out: list[TactileFrame] = []
    while len(out) < n:
        cmds = [OFF, _command(rng), _command(rng)]
        frame = TactileFrame(0.0, tuple(rng.choice(cmds) for _ in range(NUM_TACTORS)), Cue.DISPLAY)
        out += [frame] * rng.randrange(1, 6)  # the same frame repeated
        equal = TactileFrame(0.0, tuple(dataclasses.replace(c) for c in frame.tactors), Cue.DISPLAY)
        out.append(equal)  # equal tactors, other objects
        nudged = tuple(
            dataclasses.replace(c, frequency_hz=c.frequency_hz + 0.001) for c in frame.tactors
        )
        out.append(TactileFrame(0.0, nudged, Cue.DISPLAY))  # differs below 0.1 Hz
    return out[:n]


def _seqs(writes: list[bytes]) -> list[int]:
    decoder = p.FrameDecoder()
    msgs = [m for w in writes for m in decoder.feed(w)]
    assert len(msgs) == len(writes) and decoder.stats.errors == 0
    return [m.seq for m in msgs]


async def test_commands_and_repeats_are_the_full_messages_bytes() -> None:
    rng = random.Random(14)
    wire, stats = Wire(), TcuLinkStats()
    writer = FrameWriter(stats)
    frames = _frames(rng, 700)  # the seq wraps twice
    for seq, frame in enumerate(frames):
        assert writer.command(wire, frame) == seq & 0xFF
        assert wire.writes[-1] == full(frame, seq), (seq, frame)
    seqs = _seqs(wire.writes)
    assert seqs == [i & 0xFF for i in range(len(frames))]
    assert (stats.frames_sent, stats.commands_sent) == (len(frames), len(frames))


async def test_every_message_type_numbered_through_the_wrap() -> None:
    rng = random.Random(3)
    wire, stats = Wire(), TcuLinkStats()
    writer = FrameWriter(stats)
    frames = _frames(rng, 40)
    others: list[tuple[p.Message, str]] = [
        (p.Heartbeat(0), "heartbeats_sent"),
        (PARAMS, "params_sent"),
        (p.Arm(0, arm=True, token=513), "arms_sent"),
        (p.Arm(0, arm=False, token=0), "arms_sent"),
        (p.Hello(0, nonce=0xDEADBEEF), "hellos_sent"),
    ]
    expected: list[bytes] = []
    for seq in range(600):
        if rng.random() < 0.5:
            frame = rng.choice(frames)
            writer.command(wire, frame)
            expected.append(full(frame, seq))
        else:
            msg, counter = rng.choice(others)
            assert writer.write(wire, msg, counter) == seq & 0xFF
            expected.append(p.encode(dataclasses.replace(msg, seq=seq & 0xFF)))
    assert wire.writes == expected
    assert _seqs(wire.writes) == [i & 0xFF for i in range(600)]
    assert stats.frames_sent == 600
    assert (
        stats.commands_sent
        + stats.heartbeats_sent
        + stats.params_sent
        + stats.arms_sent
        + (stats.hellos_sent)
        == 600
    )


def _telem(state: int) -> p.Telem:
    zeros = (0,) * NUM_TACTORS
    return p.Telem(0, p.PROTO_VERSION, 0, state, 2, 100, 0, zeros, zeros, 0, 0)


async def test_command_periods_write_what_the_full_messages_encode_to() -> None:
    """The periods as the link sends them: PARAMS, ARM, then the newest frame repeated
    through the wrap; a frame gone stale leaves a disarmed device a heartbeat."""
    wire, stats = Wire(), TcuLinkStats()
    writer, outbox = FrameWriter(stats), Outbox(max_age_s=0.25)
    device = DeviceSession(stats, arm=True, stale_after_s=0.2)
    device.attach()
    assert device.on_ident(p.Ident(0, p.PROTO_VERSION, device.nonce, NUM_TACTORS, 16, 7))
    assert device.on_telem(_telem(state=0), 0.0)
    frames = _frames(random.Random(5), 300)
    outbox.submit(frames[0], 0.0)
    writer.period(wire, 0.0, outbox, device, PARAMS)
    assert wire.writes == [
        p.encode(dataclasses.replace(PARAMS, seq=0)),
        p.encode(p.Arm(1, arm=True, token=2)),
        full(frames[0], 2),
    ]
    for i, frame in enumerate(frames[1:], start=1):
        now_s = i * 0.02
        assert device.on_telem(dataclasses.replace(_telem(p.STATE_ARMED), device_ms=100 + i), now_s)
        outbox.submit(frame, now_s)
        writer.period(wire, now_s, outbox, device, PARAMS)
        assert wire.writes[-1] == full(frame, (i + 2) & 0xFF)
    assert len(wire.writes) == len(frames) + 2
    device.on_telem(dataclasses.replace(_telem(0), device_ms=1000), 6.5)  # disarmed now
    writer.period(wire, 7.0, outbox, device, PARAMS)  # the frame is stale: a heartbeat
    assert wire.writes[-1] == p.encode(p.Heartbeat((len(frames) + 2) & 0xFF))
    assert _seqs(wire.writes) == [i & 0xFF for i in range(len(wire.writes))]
    off_seq = writer.all_off(wire)
    assert wire.writes[-2:] == [
        full(TactileFrame.all_off(0.0), off_seq),
        p.encode(p.Arm((off_seq + 1) & 0xFF, arm=False, token=0)),
    ]
