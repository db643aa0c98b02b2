"""The ``plot``, ``export`` and ``replay`` subcommands, for the lead's ``tactile-hil`` parser.

Matplotlib and the TCU link are imported inside the commands, so registering them is cheap.
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from pathlib import Path
from typing import Any

from tactile_hil.errors import TransportUnavailable


def add_parsers(subparsers: argparse._SubParsersAction[Any]) -> None:
    """Register ``plot RUN [--out DIR]``, ``export RUN --csv [--out FILE]`` and
    ``replay RUN [--tcu URL] [--speed N]``.

    Each sets ``func(args) -> int``: 0 on success, 1 when the recording cannot be read (or,
    for replay, the TCU cannot be reached).
    """
    plot = subparsers.add_parser("plot", help="draw the paper's Figs 14-21 from a recording")
    plot.add_argument("run", type=Path, metavar="RUN", help="recording file (.sqlite)")
    plot.add_argument("--out", type=Path, help="folder for the PNG files (default: RUN-figs/)")
    plot.set_defaults(func=_plot)

    export = subparsers.add_parser("export", help="flatten a recording to one row per tick")
    export.add_argument("run", type=Path, metavar="RUN", help="recording file (.sqlite)")
    export.add_argument("--csv", action="store_true", required=True, help="write CSV")
    export.add_argument("--out", type=Path, help="output file (default: RUN with .csv)")
    export.set_defaults(func=_export)

    replay = subparsers.add_parser("replay", help="play a recording's frames to a TCU again")
    replay.add_argument("run", type=Path, metavar="RUN", help="recording file (.sqlite)")
    replay.add_argument("--tcu", default="fake", help="fake | qemu | a pyserial URL")
    replay.add_argument("--speed", type=float, default=1.0, help="N times as fast as recorded")
    replay.set_defaults(func=_replay)


def _fail(command: str, exc: Exception) -> int:
    print(f"tactile-hil {command}: {exc}", file=sys.stderr)
    return 1


def _plot(args: argparse.Namespace) -> int:
    from tactile_hil.record.plot import plot_run

    out_dir = args.out or args.run.with_name(f"{args.run.stem}-figs")
    try:
        written = plot_run(args.run, out_dir)
    except (FileNotFoundError, ValueError) as exc:
        return _fail("plot", exc)
    for path in written:
        print(path)
    return 0


def _export(args: argparse.Namespace) -> int:
    from tactile_hil.record.export import export_csv

    try:
        written = export_csv(args.run, args.out)
    except (FileNotFoundError, ValueError) as exc:
        return _fail("export", exc)
    print(written)
    return 0


def _replay(args: argparse.Namespace) -> int:
    from tactile_hil.record.replay import replay_run

    try:
        result = asyncio.run(replay_run(args.run, args.tcu, args.speed))
    except (FileNotFoundError, ValueError, TransportUnavailable) as exc:
        return _fail("replay", exc)
    link = result.link
    print(
        f"replayed {result.frames_submitted} frames in {result.duration_s:.1f} s:"
        f" {link.commands_sent} commands sent, {link.frames_acked} acknowledged,"
        f" {link.telemetry_received} telemetry"
    )
    return 0
