"""Replay: the recorded frames, rebuilt exactly, played to a real fake-TCU process."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from tactile_hil.record.cli import add_parsers
from tactile_hil.record.recorder import Recorder
from tactile_hil.record.replay import recorded_frames, replay_run
from tactile_hil.record.sample import synthetic_tick

# 44-50 s of the synthetic manoeuvre: display pulses, then the vertical alert.
TICKS = [synthetic_tick(44.0 + i / 50.0, 1000.0 + i / 50.0) for i in range(151)]


@pytest.fixture
def run_file(tmp_path: Path) -> Path:
    path = tmp_path / "run.sqlite"
    rec = Recorder.open(path, {"aircraft": "c172p"})
    for tick in TICKS:
        rec.record_tick(tick)
    rec.close()
    return path


def test_frames_are_rebuilt_exactly(run_file: Path) -> None:
    wall_s, frames = recorded_frames(run_file)
    assert frames == [tick.frame for tick in TICKS]
    assert wall_s.tolist() == [tick.wall_s for tick in TICKS]
    assert {frame.cue.value for frame in frames} == {"display", "alert_vertical"}


async def test_replay_to_a_fake_tcu_process(run_file: Path) -> None:
    result = await replay_run(run_file, "fake", speed=6.0)
    assert result.frames_submitted == len(TICKS)
    link = result.link
    assert link.commands_sent >= 1 and link.frames_acked >= 1 and link.telemetry_received >= 1
    assert link.decoder.crc_errors == 0


async def test_replay_refuses_a_bad_speed(run_file: Path) -> None:
    with pytest.raises(ValueError, match="speed"):
        await replay_run(run_file, "fake", speed=0.0)


def test_cli_replay_reports_an_unreachable_tcu(
    run_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    parser = argparse.ArgumentParser(prog="tactile-hil")
    add_parsers(parser.add_subparsers(required=True))
    args = parser.parse_args(["replay", str(run_file), "--tcu", str(tmp_path / "no-tty")])
    assert args.func(args) == 1
    assert "does not exist" in capsys.readouterr().err
