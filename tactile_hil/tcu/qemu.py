"""Run the real TCU firmware under QEMU as a TCU the link can reach (``--tcu qemu``).

Its cost benchmark (``-icount`` instruction counts) is ``tactile_hil.bench.firmware``.

The firmware's QEMU board (``firmware/boards/qemu``, machine ``mps2-an385``) simulates the 16
motors and encoders inside the emulated Cortex-M3 and speaks the wire protocol on UART0. QEMU
serves that UART as a TCP server, so the daemon's own ``TcuLink`` reaches it with a
``socket://127.0.0.1:PORT`` URL, the same code path as a USB-serial device.

Timing: QEMU runs in its default mode, where SysTick follows host time. On a loaded host the
emulated clock can run slower than the wall clock (0.8x was measured with both cores busy);
everything the firmware decides is in its own time (``device_ms`` in TELEM). A host starved
for a few ms can also deliver two SysTicks back to back, and the firmware's main loop then runs
one control update for two plant periods; INSTRUCTION_CLOCK rules that out where a comparison
needs every update.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

from tactile_hil.errors import TransportUnavailable
from tactile_hil.tcu.children import stop_child

FIRMWARE_DIR = Path(__file__).resolve().parents[2] / "firmware"
MACHINE = "mps2-an385"  # the PIL target; firmware/README.md says why
# QEMU machine -> the make target and build directory of its image of the simulated board.
IMAGES = {"mps2-an385": "qemu", "lm3s6965evb": "lm3s6965"}
BUILD_TIMEOUT_S = 120.0  # a clean build takes about 1 s; this only bounds a stuck make
# The guest clock counted in instructions (1 ns each; idle time follows the host) instead of
# following the host: a starved host delays the ticks but cannot merge two, so no control
# update is skipped. The device then runs at 0.75 of real time quiet, 0.5 with both cores
# busy: right for comparing the firmware's control with the Python model, too slow for
# ``--tcu qemu`` in front of a pilot.
INSTRUCTION_CLOCK = ("-icount", "shift=0,sleep=on,align=off")
START_TIMEOUT_S = 10.0  # QEMU listens within about 0.1 s
_BIND_ATTEMPTS = 3  # the free port found below can be taken before QEMU binds it


def default_elf(machine: str = MACHINE) -> Path:
    """Path of the firmware image for ``machine`` that ``build_firmware`` writes."""
    return FIRMWARE_DIR / "build" / IMAGES[machine] / "tcu.elf"


def build_firmware(machine: str = MACHINE) -> Path:
    """Build (or bring up to date) the image for ``machine`` and return its path.

    Raises TransportUnavailable if make or the ARM toolchain is missing or the build fails,
    KeyError for a machine not in IMAGES.
    """
    make_firmware(IMAGES[machine])
    return default_elf(machine)


def make_firmware(target: str) -> None:
    """``make -C firmware TARGET``; raises TransportUnavailable if the tools are missing or
    the build fails."""
    if shutil.which("make") is None or shutil.which("arm-none-eabi-gcc") is None:
        raise TransportUnavailable(
            "building the firmware needs make and arm-none-eabi-gcc "
            "(Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi)"
        )
    try:
        done = subprocess.run(
            ["make", "-C", str(FIRMWARE_DIR), target],
            capture_output=True,
            text=True,
            timeout=BUILD_TIMEOUT_S,
            check=False,
        )
    except subprocess.TimeoutExpired as exc:
        raise TransportUnavailable(f"firmware build did not finish in {BUILD_TIMEOUT_S} s") from exc
    if done.returncode != 0:
        raise TransportUnavailable(f"firmware build failed:\n{done.stdout}{done.stderr}")


def firmware_qemu_command(
    elf: Path, tcp_port: int, *extra: str, machine: str = MACHINE
) -> list[str]:
    """The QEMU command line for ``elf`` with UART0 served on 127.0.0.1:``tcp_port``.

    ``wait=off``: the firmware boots at once and telemetry sent while no host is connected is
    dropped, as on a real serial line; a host can connect, leave and come back at any time.
    ``-no-reboot``: a watchdog reset or a fault ends QEMU instead of rebooting quietly.
    """
    return [
        "qemu-system-arm",
        "-M",
        machine,
        "-nographic",
        "-monitor",
        "none",
        "-no-reboot",
        "-semihosting-config",
        "enable=on,target=native",
        "-kernel",
        str(elf),
        "-serial",
        f"tcp:127.0.0.1:{tcp_port},server=on,wait=off",
        *extra,
    ]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def _wait_listening(proc: subprocess.Popen[bytes], port: int, timeout_s: float) -> bool:
    """True once QEMU accepts on ``port``; False if it exited first or the time ran out."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        try:
            # QEMU serves one client at a time and listens again when it leaves.
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return True
        except OSError:
            time.sleep(0.02)
    return False


def start_qemu_tcu(
    elf: Path | None = None, *extra: str, machine: str = MACHINE
) -> tuple[subprocess.Popen[bytes], str]:
    """Start the firmware under QEMU; returns the process and the link URL.

    ``elf`` None builds the image for ``machine`` first. ``extra`` is appended to the QEMU
    command (e.g. ``-serial``, ``tcp:...`` for UART1). Always pair with
    ``tactile_hil.tcu.children.stop_child``.
    Raises TransportUnavailable if qemu-system-arm is missing, the build fails, or QEMU does
    not listen within START_TIMEOUT_S.
    """
    # The image first: a wrong path is the caller's mistake, whatever is installed.
    image = build_firmware(machine) if elf is None else elf
    if not image.is_file():
        raise TransportUnavailable(f"no firmware image at {image}")
    if shutil.which("qemu-system-arm") is None:
        raise TransportUnavailable("qemu-system-arm is not installed (Debian: qemu-system-arm)")
    error = ""
    for _ in range(_BIND_ATTEMPTS):
        port = _free_port()
        # stderr to a file, not a pipe: nobody reads a pipe while QEMU runs for hours.
        with tempfile.TemporaryFile() as log:
            proc = subprocess.Popen(
                firmware_qemu_command(image, port, *extra, machine=machine),
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=log,
            )
            if _wait_listening(proc, port, START_TIMEOUT_S):
                return proc, f"socket://127.0.0.1:{port}"
            stop_child(proc)
            log.seek(0)
            error = log.read().decode(errors="replace").strip()
    raise TransportUnavailable(f"QEMU did not start the firmware: {error}")
