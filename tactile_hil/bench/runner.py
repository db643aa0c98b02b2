"""``tactile-hil bench``: every benchmark figure, as one JSON object.

Each group is a module of this package with a ``bench_figures() -> dict``; this module only
runs them in one process, one after the other, and merges the results. Each group's dict
carries a ``method`` string that says how its figures were measured; it is moved to
``methods``. A group may also return ``failed``, a list of reasons (the soak does): they go
to ``errors`` and the command exits 1, with the figures still printed.
Speed targets are checked here and in the issue notes, never in timed unit tests.
"""

from __future__ import annotations

import importlib
import json
import platform
import sys
import time
from collections.abc import Callable
from typing import Any

# Group name -> module with bench_figures(). Order: cheap first.
GROUPS: dict[str, str] = {
    "pipeline": "tactile_hil.bench.pipeline",
    "flc": "tactile_hil.bench.flc",
    "jsbsim": "tactile_hil.bench.jsbsim",
    "xplane": "tactile_hil.bench.xplane",
    "tactor": "tactile_hil.bench.tactor",
    "tcu": "tactile_hil.bench.tcu",
    "record": "tactile_hil.bench.record",
    "system": "tactile_hil.bench.system",
    "latency": "tactile_hil.bench.latency",
    "web": "tactile_hil.bench.web",
    "firmware": "tactile_hil.bench.firmware",
    "hostile": "tactile_hil.bench.hostile",
    "soak": "tactile_hil.bench.soak",
    "campaign": "tactile_hil.bench.campaign",
    "joystick": "tactile_hil.bench.joystick",
}
QUICK_OK = frozenset(GROUPS) - {"soak"}
# --quick: every group but the soak, the slow ones with fewer samples (under 2 minutes).
QUICK_ARGS: dict[str, dict[str, Any]] = {
    "flc": {"rounds": 1, "skfuzzy_per_round": 10, "agreement_random": 200},
    "record": {"duration_s": 60.0},
    "latency": {"count": 8},
    "system": {"cpu_window_s": 4.0, "latency_samples": 400},
    "tcu": {"calls_window_s": 4.0},
    "web": {"window_s": 2.5, "pairs": 1},
    "campaign": {"batch_seeds": 1, "paper_seeds": 1},
    "hostile": {"fuzz_n": 5_000, "flood_s": 2.0, "recoveries": 3, "reloads": 3},
}


def run_groups(
    only: list[str] | None = None, quick: bool = False, hog_cores: int = 0
) -> dict[str, Any]:
    from tactile_hil.bench.hog import hogs

    with hogs(hog_cores):
        out = _run_chosen(only, quick)
    out["bench_hog_cores"] = hog_cores
    if hog_cores:
        out["methods"]["hog"] = (
            f"{hog_cores} child process(es) spinning a Python loop, each pinned to its own "
            "core, ran for the whole bench run (figures measured beside them)"
        )
    return out


def _run_chosen(only: list[str] | None, quick: bool) -> dict[str, Any]:
    figures: dict[str, Any] = {}
    methods: dict[str, str] = {}
    errors: dict[str, str] = {}
    chosen = [g for g in GROUPS if (not only or g in only) and not (quick and g not in QUICK_OK)]
    for n, group in enumerate(chosen, start=1):
        started = time.perf_counter()
        _progress(f"[{n}/{len(chosen)}] {group} ...")
        try:
            module = importlib.import_module(GROUPS[group])
            fn: Callable[..., dict[str, Any]] = module.bench_figures
            result = dict(fn(**(QUICK_ARGS.get(group, {}) if quick else {})))
        except Exception as exc:  # a broken group must not hide the others' figures
            errors[group] = f"{type(exc).__name__}: {exc}"
            _progress(f"[{n}/{len(chosen)}] {group} FAILED: {errors[group]}")
            continue
        method = result.pop("method", None)
        if method:
            methods[group] = str(method)
        failed = result.pop("failed", None)  # a group's own verdict: figures kept, run fails
        if failed:
            errors[group] = "; ".join(failed)
        figures.update(result)
        figures[f"bench_{group}_s"] = round(time.perf_counter() - started, 2)
        _progress(f"[{n}/{len(chosen)}] {group} done in {figures[f'bench_{group}_s']} s")
    out: dict[str, Any] = dict(figures)
    out["methods"] = methods
    out["machine"] = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
    }
    if errors:
        out["errors"] = errors
    return out


def _progress(line: str) -> None:
    """One line per group on stderr: stdout carries only the figures."""
    sys.stderr.write(f"bench: {line}\n")
    sys.stderr.flush()


def main(
    *, json_output: bool, only: list[str] | None = None, quick: bool = False, hog_cores: int = 0
) -> int:
    from tactile_hil.logs import configure_logging

    # The groups run real links and daemons in this process: only their warnings show.
    configure_logging(level="warning")
    result = run_groups(only, quick, hog_cores)
    if json_output:
        json.dump(result, sys.stdout, indent=2, sort_keys=True)
        sys.stdout.write("\n")
    else:
        for key in sorted(k for k in result if k not in ("methods", "machine", "errors")):
            print(f"{key:36} {result[key]}")
        for group, method in result["methods"].items():
            print(f"[{group}] {method}")
        for group, err in result.get("errors", {}).items():
            print(f"[{group}] FAILED: {err}")
    return 1 if result.get("errors") else 0
