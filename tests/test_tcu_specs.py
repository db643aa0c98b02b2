"""``--tcu`` specs: the XBee API mode in ``?api=N``, checked before anything starts."""

from __future__ import annotations

import asyncio
import os
import tty

import pytest
from test_tcu_link_contract import running
from waiting import until

from tactile_hil.errors import ConfigError
from tactile_hil.settings import resolve_settings
from tactile_hil.tcu import xbee
from tactile_hil.tcu.address import split_api_mode
from tactile_hil.tcu.link import TcuLink
from tactile_hil.tcu.specs import open_tcu, url_endpoint
from tactile_hil.tcu.supervision import LinkState
from tactile_hil.tcu.xbee_port import DEFAULT_DEST16


@pytest.mark.parametrize(
    ("spec", "port", "escaped"),
    [
        ("/dev/ttyUSB0", "/dev/ttyUSB0", True),
        ("/dev/ttyUSB0?api=2", "/dev/ttyUSB0", True),
        ("/dev/ttyUSB0?api=1", "/dev/ttyUSB0", False),
        # pyserial's own query parameters stay with its URL.
        ("socket://h:1?logging=debug&api=1", "socket://h:1?logging=debug", False),
    ],
)
def test_api_mode_is_split_from_the_pyserial_url(spec: str, port: str, escaped: bool) -> None:
    assert split_api_mode(spec) == (port, escaped)


@pytest.mark.parametrize(
    "spec", ["xbee:/dev/ttyUSB0?api=3", "xbee:/dev/x?api=", "fake-xbee?api=1&api=2", "/dev/x?api=1"]
)
def test_bad_api_mode_is_a_one_line_config_error(spec: str) -> None:
    with pytest.raises(ConfigError) as err:
        resolve_settings({"tcu": spec}, environ={})
    message = str(err.value)
    assert message.startswith("command line: tcu: ") and "api=" in message
    assert "\n" not in message


async def test_open_tcu_rejects_a_bad_api_mode() -> None:
    with pytest.raises(ConfigError, match="api="):
        await open_tcu("fake-xbee?api=0")


async def test_fake_xbee_in_api_mode_1_arms_the_device() -> None:
    device = await open_tcu("fake-xbee?api=1")
    try:
        assert device.endpoint.url.endswith("?api=1") and device.endpoint.radio
        link = TcuLink(device.endpoint)
        async with running(link):
            await until(lambda: (t := link.latest_telemetry) is not None and t.armed, 10.0)
            assert link.state is LinkState.UP
    finally:
        await device.stop()


@pytest.mark.parametrize(("query", "escaped"), [("", True), ("?api=2", True), ("?api=1", False)])
async def test_the_link_writes_frames_in_the_spec_s_api_mode(query: str, escaped: bool) -> None:
    master, slave = os.openpty()
    try:
        port = await url_endpoint(f"xbee:{os.ttyname(slave)}{query}").connector(lambda _: None)
        tty.setraw(master)
        data = bytes((xbee.START, 0x11, 0x7D))  # bytes AP=2 escapes and AP=1 does not
        port.write(data)
        want = xbee.encode(xbee.Tx16(1, DEFAULT_DEST16, data), escaped)
        got = b""
        while len(got) < len(want):
            got += await asyncio.to_thread(os.read, master, 64)
        assert got == want
        port.close()
        await port.lost  # the transport has finished closing
    finally:
        os.close(master)
        os.close(slave)
