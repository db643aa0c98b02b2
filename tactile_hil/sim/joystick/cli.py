"""`tactile-hil joystick list|calibrate`: register with :func:`add_parser`.

SDL is loaded only when one of them runs (joystick/commands.py), not for ``--help``.
"""

from __future__ import annotations

import argparse

from tactile_hil.config.controllers import DEFAULT_CONTROLLER


def _list(args: argparse.Namespace) -> int:
    from tactile_hil.sim.joystick.commands import list_command

    return list_command(args)


def _calibrate(args: argparse.Namespace) -> int:
    from tactile_hil.sim.joystick.commands import calibrate_command

    return calibrate_command(args)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("joystick", help="game controllers for --pilot joystick: list, calibrate")
    verbs = p.add_subparsers(dest="verb", required=True)
    q = verbs.add_parser("list", help="the controllers SDL sees: index, name, GUID, axes")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=_list)
    q = verbs.add_parser("calibrate", help="move each control; writes a controllers YAML")
    q.add_argument("--out", required=True, help="the YAML file to write")
    q.add_argument("--device", type=int, default=0, help="SDL index (joystick list)")
    q.add_argument("--from", dest="base", default=DEFAULT_CONTROLLER,
                   help="mapping whose dead zones, expo, throttle range are kept")  # fmt: skip
    q.add_argument("--name", default=None, help="the mapping's name (default: file stem)")
    q.add_argument("--seconds", type=float, default=8.0, help="longest time per step")
    q.set_defaults(func=_calibrate)
