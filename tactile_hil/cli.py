"""The ``tactile-hil`` command: the surface users and scripts rely on.

Sub-commands are registered by the module that implements them; heavy imports (JSBSim,
scikit-fuzzy, matplotlib) happen inside the command, so ``tactile-hil --help`` stays fast
and a missing optional piece breaks only its own command.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from tactile_hil.errors import ConfigError, TactileHilError
from tactile_hil.settings import add_run_options

# Exit status for a configuration error: 2, with one message naming file, key and reason.
EXIT_CONFIG = 2


def _cmd_run(args: argparse.Namespace) -> int:
    from tactile_hil.lifecycle import run_foreground
    from tactile_hil.settings import loader_from_args

    return run_foreground(loader_from_args(args), log_level=args.log_level)


def _cmd_bench(args: argparse.Namespace) -> int:
    from tactile_hil.bench.runner import main as bench_main

    return bench_main(
        json_output=args.json, only=args.only, quick=args.quick, hog_cores=args.hog_cores
    )


def _hog_cores(text: str) -> int:
    from tactile_hil.bench.hog import check_hog_cores

    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}")
    try:
        check_hog_cores(int(text))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc
    return int(text)


def _cmd_explain(args: argparse.Namespace) -> int:
    from tactile_hil.logic.explain import main as explain_main

    return explain_main(args)


def _register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("run", help="fly in the foreground (default: JSBSim c172p + fake TCU)")
    add_run_options(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("bench", help="print every benchmark figure")
    p.add_argument("--json", action="store_true")
    p.add_argument("--only", action="append", default=None, help="one group (repeatable)")
    p.add_argument("--quick", action="store_true", help="every group but the soak, fewer samples")
    p.add_argument(
        "--hog-cores", type=_hog_cores, default=0, metavar="N",
        help="measure while N processes spin, one per core (default 0)",
    )  # fmt: skip
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("explain", help="what every stage computes for given flight conditions")
    from tactile_hil.logic.explain import add_arguments

    add_arguments(p)
    p.set_defaults(func=_cmd_explain)

    from tactile_hil.campaign.cli import add_parser as add_campaign_parser
    from tactile_hil.paper.cli import add_parser as add_paper_parser
    from tactile_hil.record.cli import add_parsers as add_record_parsers
    from tactile_hil.service import cli as service_cli
    from tactile_hil.sim.joystick.cli import add_parser as add_joystick_parser
    from tactile_hil.tactor.cli import add_parser as add_tactor_parser
    from tactile_hil.web.cli import add_parser as add_view_parser

    service_cli.add_parsers(sub)
    add_record_parsers(sub)
    add_view_parser(sub)
    add_tactor_parser(sub)
    add_paper_parser(sub)
    add_campaign_parser(sub)
    add_joystick_parser(sub)
    # These two own their option parsing (main() hands them the rest of the line); they
    # are listed here for --help.
    sub.add_parser("fake-tcu", help="the emulated TCU process (pty, TCP or XBee pair)")
    sub.add_parser("fake-xplane", help="a test-harness X-Plane on loopback")


# Sub-commands that are whole programs of their own: module path of their main(argv).
PROGRAMS = {
    "fake-tcu": "tactile_hil.fake_tcu.cli",
    "fake-xplane": "tactile_hil.sim.xplane.fake",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tactile-hil",
        description="Tactile flight-path and envelope display: hardware-in-the-loop bridge.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in PROGRAMS:
        import importlib

        program: Callable[[list[str]], int] = importlib.import_module(PROGRAMS[argv[0]]).main
        return program(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        result: int = args.func(args)
    except ConfigError as exc:
        print(f"tactile-hil: configuration error: {exc}", file=sys.stderr)
        return EXIT_CONFIG
    except TactileHilError as exc:
        print(f"tactile-hil: {exc}", file=sys.stderr)
        return 1
    return result


if __name__ == "__main__":
    sys.exit(main())
