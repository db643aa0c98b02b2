"""The emulated XBee pair: delivery, TX status, loss, duplicates, split telemetry."""

from __future__ import annotations

from tactile_hil.fake_tcu.xbee_pair import REMOTE_MY, XBeePair
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu import xbee

ZEROS = (0,) * 16


def _host_frames(pair: XBeePair, now_s: float, escaped: bool = True) -> list[xbee.ApiFrame]:
    to_host, _ = pair.poll(now_s)
    return xbee.ApiParser(escaped).feed(to_host)


def test_tx_delivered_after_delay_with_status() -> None:
    pair = XBeePair(delay_s=0.01)
    cmd = p.encode(p.Heartbeat(1))
    pair.from_host(xbee.encode(xbee.Tx16(5, REMOTE_MY, cmd)), 0.0)
    assert pair.poll(0.005) == (b"", b"")
    to_host, to_device = pair.poll(0.01)
    assert to_device == cmd
    assert xbee.ApiParser().feed(to_host) == [xbee.TxStatus(5, xbee.TX_SUCCESS)]


def test_frame_id_zero_gets_no_status_and_oversize_is_refused() -> None:
    pair = XBeePair(escaped=False)
    pair.from_host(xbee.encode(xbee.Tx16(0, REMOTE_MY, b"x"), False), 0.0)
    pair.from_host(xbee.encode(xbee.Tx16(9, REMOTE_MY, bytes(101)), False), 0.0)
    assert _host_frames(pair, 1.0, escaped=False) == [xbee.TxStatus(9, 0x74)]


def test_total_loss_gives_no_ack_and_nothing_delivered() -> None:
    pair = XBeePair(loss=1.0, retries=3, seed=1)
    pair.from_host(xbee.encode(xbee.Tx16(1, REMOTE_MY, b"abc")), 0.0)
    to_host, to_device = pair.poll(1.0)
    assert to_device == b""
    assert xbee.ApiParser().feed(to_host) == [xbee.TxStatus(1, xbee.TX_NO_ACK)]
    assert pair.stats.air_attempts == 4


def test_lost_acks_duplicate_frames_and_the_tcu_decoder_drops_them() -> None:
    pair = XBeePair(loss=0.4, seed=7)
    for seq in range(250):
        pair.from_host(
            xbee.encode(xbee.Tx16(seq % 255 + 1, REMOTE_MY, p.encode(p.Heartbeat(seq % 256)))),
            seq * 0.02,
        )
    _, to_device = pair.poll(100.0)
    tcu = p.FrameDecoder()
    got = tcu.feed(to_device)
    assert pair.stats.duplicates_delivered > 0 and pair.stats.no_ack > 0
    # One frame at a time on the air: a retry's copy follows its original, and the TCU's
    # decoder drops every copy; what gets through is in order.
    assert tcu.stats.duplicates == pair.stats.duplicates_delivered
    seqs = [m.seq for m in got]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs) >= 250 - pair.stats.no_ack


def test_telemetry_split_across_rf_packets_reassembles() -> None:
    pair = XBeePair(packet_bytes=32)
    telem = p.encode(p.Telem(3, 1, 2, 1, 0, 1000, 0, ZEROS, ZEROS, 5, 0))
    pair.from_device(telem + telem, 0.0)
    rx = _host_frames(pair, 1.0)
    assert len(rx) == 5 and all(isinstance(f, xbee.Rx16) and len(f.data) <= 32 for f in rx)
    host = p.FrameDecoder()
    msgs = [m for f in rx if isinstance(f, xbee.Rx16) for m in host.feed(f.data)]
    assert len(msgs) == 1 and host.stats.duplicates == 1  # same seq twice: the copy dropped


def test_at_queries() -> None:
    pair = XBeePair(escaped=True)
    pair.from_host(
        xbee.encode(xbee.AtCommand(1, b"AP")) + xbee.encode(xbee.AtCommand(2, b"ZZ")), 0.0
    )
    assert _host_frames(pair, 0.0) == [
        xbee.AtResponse(1, b"AP", 0, b"\x02"),
        xbee.AtResponse(2, b"ZZ", 2, b""),
    ]
