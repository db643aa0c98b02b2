"""Campaigns on real Dask: a local cluster, a `dask scheduler` with two `dask worker`
processes on 127.0.0.1, a worker killed mid-campaign, an interrupted run resumed, a flight
that fails, and the specs that are refused."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest

from tactile_hil.campaign.engine import run_campaign
from tactile_hil.campaign.spec import load_campaign
from tactile_hil.campaign.store import ResultStore
from tactile_hil.cli import main as cli_main

# A dozen short flights: 1 aircraft x 2 scenarios x 2 pilots x 3 seeds.
SPEC = """
name: test
aircraft: [c172p]
scenarios:
  - {name: high-g, lead_in_s: 0.5, until_s: 4}
  - {name: paper, lead_in_s: 0.5, until_s: 4}
pilots: [reacting, baseline]
seeds: {first: 0, last: 2}
"""
TIMEOUT_S = 600.0  # a whole campaign on a loaded two-core machine


def _spec(tmp: Path, text: str = SPEC) -> Path:
    path = tmp / "spec.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _rows(out: Path) -> list[dict[str, Any]]:
    return ResultStore(out).table().to_pylist()


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, Any]]:
    """The dozen flights on the default engine: a local cluster of 2 worker processes."""
    tmp = tmp_path_factory.mktemp("local")
    result = run_campaign(load_campaign(_spec(tmp)), tmp / "out", workers=2)
    assert (result.total, result.ran, result.failed) == (12, 12, 0)
    return _rows(tmp / "out")


def test_local_cluster_rows_summary_and_plots(
    reference: list[dict[str, Any]], tmp_path: Path
) -> None:
    assert len(reference) == 12 and len({r["key"] for r in reference}) == 12
    assert all(r["status"] == "ok" and r["ticks"] > 150 for r in reference)
    # The seed varies the flight; the pilot does not vary the air it flies in.
    by = {(r["scenario"], r["pilot"], r["seed"]): r for r in reference}
    assert len({by[("paper", "baseline", s)]["wind_kt"] for s in range(3)}) == 3
    for s in range(3):
        assert by[("paper", "baseline", s)]["wind_kt"] == by[("paper", "reacting", s)]["wind_kt"]
    # The CLI writes the summary and the plots from the same rows (nothing re-flown), and
    # only from this spec's: a row keyed by older code in the same folder is left out.
    out = tmp_path / "out"
    ResultStore(out).write(reference)
    ResultStore(out).write([{**reference[0], "key": "0" * len(reference[0]["key"])}])
    assert cli_main(["campaign", str(_spec(tmp_path)), "--out", str(out), "--workers", "1"]) == 0
    summary = (out / "summary.csv").read_text().splitlines()
    assert summary[0].startswith("display,scenario,pilot,flights")
    assert len(summary) == 1 + 4  # 2 scenarios x 2 pilots
    flights = summary[0].split(",").index("flights")
    assert [line.split(",")[flights] for line in summary[1:]] == ["3"] * 4
    assert (out / "summary.md").read_text().count("\n") == 2 + 4
    assert (out / "lead_times.png").stat().st_size > 5000
    assert (out / "exceedances.png").stat().st_size > 5000
    parts = list((out / "flights").glob("part-*.parquet"))
    assert len(parts) == 2 and sum(pq.read_table(p).num_rows for p in parts) == 13


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


@contextlib.contextmanager
def dask_cluster(tmp: Path) -> Iterator[tuple[str, dict[str, subprocess.Popen[bytes]]]]:
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1, free ports."""
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    procs: dict[str, subprocess.Popen[bytes]] = {}

    def start(name: str, argv: list[str]) -> None:
        log = (tmp / f"{name}.log").open("wb")
        procs[name] = subprocess.Popen(argv, stdout=log, stderr=log, start_new_session=True)

    try:
        start("scheduler", [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                            "--no-dashboard"])  # fmt: skip
        for name in ("w1", "w2"):
            start(name, [*dask, "worker", address, "--name", name, "--nthreads", "1",
                         "--host", "127.0.0.1", "--no-dashboard"])  # fmt: skip
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        yield address, procs
    finally:
        for proc in procs.values():
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in procs.values():
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def _campaign_cli(spec: Path, out: Path, *extra: str) -> subprocess.Popen[str]:
    argv = [sys.executable, "-m", "tactile_hil.cli", "campaign", str(spec), "--out", str(out)]
    return subprocess.Popen([*argv, *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)  # fmt: skip


def test_an_external_cluster_gives_the_same_rows(
    reference: list[dict[str, Any]], tmp_path: Path
) -> None:
    with dask_cluster(tmp_path) as (address, _):
        proc = _campaign_cli(_spec(tmp_path), tmp_path / "out", "--scheduler", address)
        stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 0, stderr
    assert "12 flown (0 failed)" in stdout
    assert _rows(tmp_path / "out") == reference


def test_a_worker_killed_mid_campaign_loses_nothing(
    reference: list[dict[str, Any]], tmp_path: Path
) -> None:
    from distributed import Client

    with dask_cluster(tmp_path) as (address, procs):
        proc = _campaign_cli(_spec(tmp_path), tmp_path / "out", "--scheduler", address)
        with Client(address, timeout="30s") as client:
            victim = None
            deadline = time.monotonic() + TIMEOUT_S
            while victim is None and time.monotonic() < deadline:
                info = client.scheduler_info()["workers"]
                busy = [a for a, tasks in client.processing().items() if tasks]
                names = [info[a]["name"] for a in busy if a in info]
                victim = names[0] if names else None
                time.sleep(0.05)
            assert victim is not None, "no worker ever ran a flight"
            os.killpg(procs[victim].pid, signal.SIGKILL)  # the worker and its nanny
        stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 0, stderr
    assert "12 flown (0 failed)" in stdout
    rows = _rows(tmp_path / "out")
    assert rows == reference  # every flight once, the same rows


def test_an_interrupted_campaign_resumes_where_it_stopped(
    reference: list[dict[str, Any]], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    spec = _spec(tmp_path)
    proc = _campaign_cli(spec, out, "--workers", "1")
    deadline = time.monotonic() + TIMEOUT_S
    while not _rows(out):  # until the first part is on disk
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)  # as a service manager would; Ctrl-C takes the same path
    _, stderr = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 130, stderr
    assert "run again to resume" in stderr
    saved = _rows(out)
    assert 1 <= len(saved) < 12 and all(r in reference for r in saved)
    again = _campaign_cli(spec, out, "--workers", "2")
    stdout, stderr = again.communicate(timeout=TIMEOUT_S)
    assert again.returncode == 0, stderr
    assert f"{len(saved)} already done, {12 - len(saved)} flown" in stdout
    assert _rows(out) == reference


def test_a_failing_flight_is_a_row_with_its_error_and_the_campaign_goes_on(
    tmp_path: Path,
) -> None:
    from tactile_hil.config.loader import CONFIG_ROOT

    broken = tmp_path / "broken.yaml"
    text = (CONFIG_ROOT / "aircraft" / "c172p.yaml").read_text()
    broken.write_text(text.replace("jsbsim_model: c172p", "jsbsim_model: no-such-model"))
    assert broken.read_text() != text
    spec = _spec(tmp_path, SPEC.replace("[c172p]", f"[c172p, {broken}]")
                 .replace("last: 2", "last: 0").replace("pilots: [reacting, baseline]",
                                                        "pilots: [baseline]"))  # fmt: skip
    campaign = load_campaign(spec)
    result = run_campaign(campaign, tmp_path / "out", workers=1)
    assert (result.total, result.ran, result.failed) == (4, 4, 2)
    rows = _rows(tmp_path / "out")
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 2
    assert all("JSBSim has no model 'no-such-model'" in r["error"] for r in failed)
    assert all(r["exceedances"] is not None for r in rows if r["status"] == "ok")
    # Failed flights count as finished; --retry-failed flies them again.
    assert run_campaign(campaign, tmp_path / "out", workers=1).ran == 0
    assert run_campaign(campaign, tmp_path / "out", workers=1, retry_failed=True).ran == 2
    assert len(_rows(tmp_path / "out")) == 4


@pytest.mark.parametrize(
    ("change", "key", "reason"),
    [
        (("[c172p]", "[c172p, concorde]"), "aircraft[1]", "unknown aircraft 'concorde'"),
        (("pilots: [reacting, baseline]", "pilots: []"), "pilots", "at least 1 item"),
        (("{first: 0, last: 2}", "{first: 5, last: 2}"), "seeds", "last (2) is below first (5)"),
        (("{first: 0, last: 2}", "{first: -1, last: 2}"), "seeds.first", "greater than or equal"),
        (("name: paper", "name: no-such-scenario"), "scenarios[1]", "unknown scenarios"),
    ],
)
def test_a_bad_spec_is_one_line_naming_the_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], change: tuple[str, str], key: str,
    reason: str,
) -> None:  # fmt: skip
    old, new = change
    assert old in SPEC
    spec = _spec(tmp_path, SPEC.replace(old, new))
    code = cli_main(["campaign", str(spec), "--out", str(tmp_path / "out"), "--dry-run"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1, err
    assert f"{spec}: {key}: " in err and reason in err, err
    assert not (tmp_path / "out").exists()


def test_dry_run_counts_and_estimates(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = _spec(tmp_path)
    assert cli_main(["campaign", str(spec), "--out", str(tmp_path / "o"), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "12 flights (1 aircraft x 2 scenarios x 2 pilots x 3 seeds x 1 displays)" in out
    assert "12 to fly" in out and "min on" in out
