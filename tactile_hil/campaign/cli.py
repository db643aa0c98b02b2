"""``tactile-hil campaign SPEC.yaml --out DIR``: many flights, their rows, a summary, plots."""

from __future__ import annotations

import argparse
import dataclasses
import os
import signal
import sys
import time

from tactile_hil.campaign.spec import Campaign, ScenarioEntry, shorten

CALIBRATION_SIM_S = 4.0
EXIT_INTERRUPTED = 130


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("campaign", help="fly a matrix of flights on Dask; rows, summary, plots")
    p.add_argument("spec", help="campaign spec (YAML); see docs/campaigns.md")
    p.add_argument("--out", required=True, help="results folder (re-use it to resume)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument(
        "--workers", type=int, default=None, help="local cluster of N processes (default: cores)"
    )
    engine.add_argument(
        "--scheduler", default=None, metavar="tcp://HOST:8786", help="an existing Dask scheduler"
    )
    p.add_argument("--dry-run", action="store_true", help="print the count and a time estimate")
    p.add_argument("--retry-failed", action="store_true", help="fly failed flights again")
    p.set_defaults(func=main)


def sim_rate(campaign: Campaign) -> float:
    """Simulated seconds per CPU second of one flight here (a short flight of the first
    entry of the matrix, motor bank and all)."""
    from tactile_hil.campaign.flight import fly

    first = campaign.flights[0]
    short = shorten(first.scenario, ScenarioEntry(name=first.scenario.name,
                                                  until_s=CALIBRATION_SIM_S))  # fmt: skip
    start = time.process_time()
    fly(dataclasses.replace(first, scenario=short))
    return short.duration_s / max(time.process_time() - start, 1e-6)


def dry_run(campaign: Campaign, out: str, workers: int | None) -> str:
    from tactile_hil.campaign.store import ResultStore

    spec = campaign.spec
    done = ResultStore(out).finished()
    todo = [f for f in campaign.flights if f.key not in done]
    n = workers or os.cpu_count() or 1
    rate = sim_rate(campaign) if todo else 0.0
    sim_s = sum(f.scenario.duration_s for f in todo)
    minutes = sim_s / rate / n / 60.0 if rate else 0.0
    dims = (f"{len(spec.aircraft)} aircraft x {len(spec.scenarios)} scenarios x "
            f"{len(spec.pilots)} pilots x {spec.seeds.last - spec.seeds.first + 1} seeds x "
            f"{len(spec.displays)} displays")  # fmt: skip
    finished = len(campaign.flights) - len(todo)
    lines = [f"{len(campaign.flights)} flights ({dims}); {finished} finished, {len(todo)} to fly"]
    if todo:
        lines.append(
            f"about {minutes:.1f} min on {n} workers: {sim_s:.0f} s of flight at "
            f"{rate:.1f}x real time per worker (one {CALIBRATION_SIM_S:g} s flight measured here)"
        )
    return "\n".join(lines)


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def main(args: argparse.Namespace) -> int:
    from tactile_hil.campaign.spec import load_campaign

    if args.workers is not None and args.workers < 1:
        print("tactile-hil: --workers must be at least 1", file=sys.stderr)
        return 2
    campaign = load_campaign(args.spec)
    if args.dry_run:
        print(dry_run(campaign, args.out, args.workers))
        return 0
    from tactile_hil.campaign.engine import run_campaign
    from tactile_hil.campaign.report import write_report
    from tactile_hil.campaign.store import ResultStore

    # SIGTERM (a service manager, kill) stops like Ctrl-C: the flights done are saved.
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        result = run_campaign(
            campaign, args.out, workers=args.workers, scheduler=args.scheduler,
            retry_failed=args.retry_failed,
        )  # fmt: skip
    finally:
        signal.signal(signal.SIGTERM, previous)
    # The report is of this spec as the present code flies it: rows in the folder from
    # another spec, or keyed by older code, stay on disk but are not summarised.
    everything = ResultStore(args.out).table()
    keys = {f.key for f in campaign.flights}
    table = everything.filter([key in keys for key in everything.column("key").to_pylist()])
    paths = write_report(table, args.out)
    others = everything.num_rows - table.num_rows
    if others:
        print(f"{others} rows in {args.out} are of other flights (another spec or older code): "
              "not in the summary", file=sys.stderr)  # fmt: skip
    print(
        f"{result.total} flights: {result.skipped} already done, {result.ran} flown "
        f"({result.failed} failed) in {result.wall_s:.0f} s; " + ", ".join(str(p) for p in paths)
    )
    if result.interrupted:
        print("interrupted: the flights done are saved; run again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0
