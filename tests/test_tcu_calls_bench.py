"""The bench's per-call CPU of the TCU link inside the running daemon (bench/tcu_calls.py)
measures calls that happen: repeats and telemetry reads from the real daemon, fake X-Plane
and fake TCU processes. The figures' values are the bench's business, not this test's."""

from __future__ import annotations

from tactile_hil.bench.tcu_calls import call_figures


def test_the_daemon_repeats_and_reads_telemetry_in_the_window() -> None:
    figures = call_figures(window_s=3.0)
    # 100 Hz input: most command periods (50 Hz) are repeats after a pass; TELEM at 50 Hz.
    # Loose bounds: a loaded machine sends some periods from the link's task instead.
    assert figures["tcu_repeats_per_s"] > 5
    assert figures["tcu_telemetry_reads_per_s"] > 20
    assert 0 < figures["tcu_repeat_cpu_us"] < 100_000
    assert 0 < figures["tcu_telemetry_read_cpu_us"] < 100_000
