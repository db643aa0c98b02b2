"""The TCU link's parts with time passed in: the device session, the ack book, the outbox,
the pacer, and the link's injected clock."""

from __future__ import annotations

import asyncio
import dataclasses

from tactile_hil.fake_tcu.inprocess import InProcessTcu
from tactile_hil.model import Cue, TactileFrame, TactorCommand
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.session import AckBook, DeviceSession, Phase
from tactile_hil.tcu.stats import TcuLinkStats
from tactile_hil.tcu.supervision import LinkState
from tactile_hil.tcu.transport import Endpoint
from tactile_hil.tcu.values import implausible
from tactile_hil.tcu.writer import Outbox, Pacer

FRAME = TactileFrame(0.0, (TactorCommand(150.0, 50, 0),) * 16, Cue.DISPLAY)


def telem(state: int = 0, trip_count: int = 0, version: int = p.PROTO_VERSION) -> p.Telem:
    return p.Telem(
        seq=0,
        proto_version=version,
        ack_seq=0,
        state=state,
        trip_count=trip_count,
        device_ms=100,
        fault_mask=0,
        speed_drad_s=(0,) * 16,
        drive_20mv=(0,) * 16,
        rx_frames=0,
        rx_errors=0,
    )


def ident(dev: DeviceSession, **kw: int) -> p.Ident:
    fields = {"proto_version": p.PROTO_VERSION, "nonce": dev.nonce, "tactors": 16} | kw
    return p.Ident(0, board=p.BOARD_FAKE_TCU, device_id=7, **fields)


def test_a_device_is_identified_then_armed_once_per_telemetry() -> None:
    stats = TcuLinkStats()
    dev = DeviceSession(stats, arm=True, stale_after_s=0.2)
    dev.attach()
    assert dev.phase(port_open=True) is Phase.CONNECTED
    assert dev.hello() == p.Hello(0, dev.nonce)
    assert dev.arm_message(0.0, fresh=True) is None  # nothing known of it yet
    # Telemetry before the IDENT is not the TCU's word: not used, not identifying.
    assert not dev.on_telem(telem(trip_count=3), 0.5)
    assert stats.telemetry_unidentified == 1 and dev.telem is None
    assert dev.on_ident(ident(dev))
    assert dev.phase(port_open=True) is Phase.IDENTIFIED and dev.params_due
    assert (stats.device_board, stats.device_id) == (p.BOARD_FAKE_TCU, 7)
    assert dev.on_telem(telem(trip_count=3), 1.0)
    arm = dev.arm_message(1.0, fresh=True)
    assert arm is not None and arm.arm and arm.token == 3
    assert dev.arm_message(1.5, fresh=True) is None  # no newer telemetry since that ARM
    assert dev.on_telem(telem(state=p.STATE_ARMED, trip_count=3), 1.6)
    assert dev.phase(port_open=True) is Phase.ARMED
    old_nonce = dev.nonce
    dev.attach()  # a new port: a new nonce, identified again only by an IDENT on it
    assert dev.phase(port_open=True) is Phase.CONNECTED and dev.ever_identified
    assert dev.nonce != old_nonce
    assert not dev.on_ident(ident(dev, nonce=old_nonce))  # the former port's answer
    assert stats.idents_refused == 1


def test_another_protocol_version_is_counted_and_never_identified() -> None:
    stats = TcuLinkStats()
    dev = DeviceSession(stats, arm=True, stale_after_s=0.2)
    dev.attach()
    assert not dev.on_ident(ident(dev, proto_version=p.PROTO_VERSION + 1))
    assert not dev.on_ident(ident(dev, tactors=8))
    assert stats.idents_refused == 2 and dev.phase(port_open=True) is Phase.CONNECTED
    # An identified TCU whose telemetry is of another version is never armed either.
    assert dev.on_ident(ident(dev))
    assert not dev.on_telem(telem(version=p.PROTO_VERSION + 1), 1.0)
    assert stats.bad_version == 1 and dev.arm_message(1.0, fresh=True) is None


def test_the_ack_book_measures_the_latency_and_drops_older_seqs() -> None:
    book = AckBook()
    book.sent(1, 10.0)
    book.sent(2, 10.02)
    book.sent(3, 10.04)
    assert book.acked(2, 10.05) == 10.05 - 10.02
    assert book.acked(1, 10.06) is None  # older than an acknowledged one
    assert book.acked(3, 10.07) == 10.07 - 10.04


def test_the_outbox_reports_only_a_changed_frame() -> None:
    box = Outbox(0.25)
    assert box.submit(FRAME, 0.0)  # nothing sent yet: new
    box.sent_tactors = FRAME.tactors
    box.changed = False
    assert not box.submit(FRAME, 0.02)
    assert box.fresh(0.2) and not box.fresh(0.3)


def test_the_pacer_skips_late_periods_instead_of_bursting() -> None:
    pacer = Pacer(0.02, 0.01)
    pacer.restart(1.0)
    assert pacer.next_period(1.0) == 1.02
    assert pacer.next_period(1.5) == 1.5  # late: the period starts now, none made up


def test_a_change_right_after_a_repeat_goes_at_once_and_changes_keep_the_budget() -> None:
    gap = 0.01
    pacer = Pacer(0.02, gap)
    pacer.next_period(1.0)  # a repeat
    # One frame of burst: a changed frame 1 ms after the repeat may go (a plain gap since
    # the last frame held it until 1.01).
    assert pacer.pass_sends(1.001, changed=True)
    pacer.restart(1.001)
    pacer.next_period(1.001)
    # A second change so soon waits: the budget is one frame per gap on average.
    assert not pacer.pass_sends(1.002, changed=True)
    assert abs(pacer.early_send_s() - 1.01) < 1e-12
    # Changes as fast as they may go, for a second: never more than one per gap, plus one.
    now, sent = 1.01, 0
    while now < 2.01:
        if pacer.pass_sends(now, changed=True):
            pacer.restart(now)
            pacer.next_period(now)
            sent += 1
        now = round(now + 0.001, 6)
    assert sent <= 1.0 / gap + 1, sent
    # Repeats at the command rate (half the budget) leave the burst free again.
    for k in range(5):
        pacer.next_period(3.0 + 0.02 * k)
    assert pacer.pass_sends(3.0 + 0.02 * 4 + 0.0005, changed=True)


async def test_the_link_reads_only_its_injected_clock() -> None:
    params = load_tactor_params("set-a")
    tcu = InProcessTcu(lambda: TactorBank(params, substeps=5))
    await tcu.start()
    loop = asyncio.get_running_loop()
    offset = [0.0]
    link = TcuLink(Endpoint("in-process", tcu.connect), clock=lambda: loop.time() + offset[0])
    run = asyncio.create_task(link.run())
    try:
        deadline = loop.time() + 10.0
        while link.state is not LinkState.UP and loop.time() < deadline:
            link.submit(FRAME)
            await asyncio.sleep(0.01)
        assert link.state is LinkState.UP
        offset[0] = 5.0  # the injected clock jumps: the last telemetry is now 5 s old
        assert link.state is LinkState.STALE
    finally:
        await link.close()
        await run
        await tcu.kill()


def test_telemetry_no_motor_can_send_is_not_used() -> None:
    stats = TcuLinkStats()
    dev = DeviceSession(stats, arm=True, stale_after_s=0.2)
    dev.attach()
    assert dev.on_ident(ident(dev))
    good = telem()
    over_5v = dataclasses.replace(good, drive_20mv=(0,) * 15 + (251,))
    too_fast = dataclasses.replace(good, speed_drad_s=(40_001,) + (0,) * 15)
    assert implausible(over_5v) == "drive_v" and implausible(too_fast) == "speeds_rad_s"
    assert not dev.on_telem(over_5v, 1.0) and not dev.on_telem(too_fast, 1.1)
    assert stats.telemetry_implausible == 2 and dev.telem is None
    edge = dataclasses.replace(good, drive_20mv=(250,) * 16, speed_drad_s=(40_000,) * 16)
    assert dev.on_telem(edge, 1.2) and dev.telem == edge  # 5.0 V and 4000 rad/s are real
