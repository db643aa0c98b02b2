"""The ``plot`` and ``export`` subcommands, for the lead's ``tactile-hil`` parser."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from tactile_hil.record.export import export_csv
from tactile_hil.record.plot import plot_run


def add_parsers(subparsers: argparse._SubParsersAction[Any]) -> None:
    """Register ``plot RUN [--out DIR]`` and ``export RUN --csv [--out FILE]``.

    Each sets ``func(args) -> int``: 0 on success, 1 when the recording cannot be read.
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


def _plot(args: argparse.Namespace) -> int:
    out_dir = args.out or args.run.with_name(f"{args.run.stem}-figs")
    try:
        written = plot_run(args.run, out_dir)
    except (FileNotFoundError, ValueError) as exc:
        print(f"tactile-hil plot: {exc}", file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


def _export(args: argparse.Namespace) -> int:
    try:
        written = export_csv(args.run, args.out)
    except (FileNotFoundError, ValueError) as exc:
        print(f"tactile-hil export: {exc}", file=sys.stderr)
        return 1
    print(written)
    return 0
