"""Figs 14-21 drawn from a real recording file, and the plot/export subcommands."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from tactile_hil.record import plot
from tactile_hil.record.cli import add_parsers
from tactile_hil.record.recorder import Recorder
from tactile_hil.record.sample import synthetic_run, synthetic_telemetry

EXPECTED = [
    "fig14-pitch-bank.png",
    "fig15-load-factor.png",
    "fig16-gamma.png",
    "fig17-abdomen.png",
    "fig18-back.png",
    "fig19-right-side.png",
    "fig20-left-side.png",
    "fig21-abdomen-frequency.png",
]


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("plot") / "run.sqlite"
    rec = Recorder.open(path, {"aircraft": "c172p", "scenario": "paper"})
    for tick in synthetic_run(duration_s=120.0, rate_hz=5.0):
        rec.record_tick(tick)
        rec.record_telemetry(tick.t_s, synthetic_telemetry(int(tick.t_s * 1000), tick.frame))
    rec.close()
    return path


def test_plot_run_writes_the_eight_figures(run_file: Path, tmp_path: Path) -> None:
    written = plot.plot_run(run_file, tmp_path / "figs")
    assert [p.name for p in written] == EXPECTED
    width, height = (round(s * plot.DPI) for s in plot.SIZE_IN)
    for path in written:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        pixels = imread(path)
        assert pixels.shape[:2] == (height, width)
        assert float(np.std(pixels[..., :3])) > 0.05  # something is drawn, not a blank page


def test_site_table_covers_every_tactor_once() -> None:
    numbers = sorted(n for _, _, site in plot.SITES for n in site)
    assert numbers == list(range(1, 17))
    assert dict((stem, site) for stem, _, site in plot.SITES)["fig19-right-side"] == (
        13,
        14,
        15,
        16,
    )


def test_a_recording_without_ticks_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "empty.sqlite"
    Recorder.open(path, {}).close()
    with pytest.raises(ValueError, match="no ticks"):
        plot.plot_run(path, tmp_path / "figs")


def _cli(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="tactile-hil")
    add_parsers(parser.add_subparsers(required=True))
    args = parser.parse_args(argv)
    result: int = args.func(args)
    return result


def test_cli_export(run_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # plot's success path is plot_run, drawn above and in test_record_pipeline: not again.
    out = tmp_path / "run.csv"
    assert _cli(["export", str(run_file), "--csv", "--out", str(out)]) == 0
    assert out.is_file() and str(out) in capsys.readouterr().out


def test_cli_reports_a_missing_recording(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _cli(["plot", str(tmp_path / "nope.sqlite")]) == 1
    assert "no such recording" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _cli(["export", str(tmp_path / "nope.sqlite")])  # --csv is required
