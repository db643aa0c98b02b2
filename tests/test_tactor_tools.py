"""identify / design / step / limits / CLI on the emulated tactor (parameter set A)."""

from __future__ import annotations

import argparse
import dataclasses
import json

import pytest

from tactile_hil.errors import ConfigError
from tactile_hil.tactor.cli import add_parser
from tactile_hil.tactor.design import design_gains, eq10_peak_v, fastest_feasible
from tactile_hil.tactor.identify import identify, record_logs
from tactile_hil.tactor.limits import reachable_band_hz
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tactor.step import run_step

PARAMS = load_tactor_params()


def test_params_derived_values_match_the_note() -> None:
    assert PARAMS.tau_s == pytest.approx(0.040, abs=2e-4)
    assert PARAMS.gain_rad_s_per_v == pytest.approx(591.4, rel=1e-3)
    assert PARAMS.v_friction_v == pytest.approx(0.875, abs=1e-3)
    assert PARAMS.v_steady_v(700.0) == pytest.approx(2.06, abs=5e-3)
    assert PARAMS.time_to_speed_s(0.98 * 700.0) == pytest.approx(0.0132, abs=1e-4)
    # From a speed on the way: the rest of the same exponential.
    rest_of_it = PARAMS.time_to_speed_s(686.0) - PARAMS.time_to_speed_s(300.0)
    assert PARAMS.time_to_speed_s(686.0, from_rad_s=300.0) == pytest.approx(rest_of_it)
    assert PARAMS.time_to_speed_s(300.0, from_rad_s=686.0) == 0.0


def test_a_typo_in_the_parameter_file_names_file_and_key(tmp_path) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "k_t_nm_per_a: 1e-3\nr_ohm: 25\nj_kg_m2: 1e-9\nb_nm_s: 0\nc_nm: 0\n"
        "m_kg: 0\nr_ecc_m: 0\nmarks_per_revs: 4\n"
    )
    with pytest.raises(ConfigError) as err:
        load_tactor_params(str(bad))
    assert err.value.key == "marks_per_revs" and str(bad) in str(err.value)


@pytest.mark.parametrize("scale", [1.0, 1.3])
def test_identification_recovers_the_plant_within_one_percent(scale: float) -> None:
    truth = dataclasses.replace(PARAMS, c_nm=PARAMS.c_nm * scale, j_kg_m2=PARAMS.j_kg_m2 / scale)
    found = identify(*record_logs(truth))
    for name in ("r_ohm", "k_t_nm_per_a", "c_nm", "b_nm_s", "j_kg_m2"):
        assert getattr(found, name) == pytest.approx(getattr(truth, name), rel=0.01), name


def test_design_reproduces_the_paper_gains_and_the_voltage_check() -> None:
    design = design_gains(PARAMS, 0.02655)
    assert design.kp == pytest.approx(354.0, rel=1e-3)
    assert design.ki == pytest.approx(31343.0, rel=1e-3)
    assert design.v_peak_by_target[700.0] == pytest.approx(4.31, abs=0.01)
    assert design.feasible
    assert not design_gains(PARAMS, 0.02655, (1000.0,)).feasible
    fastest = fastest_feasible(PARAMS, 700.0)
    assert eq10_peak_v(PARAMS, fastest.omega_n_rad_s, 700.0) == pytest.approx(5.0, abs=1e-3)


def test_issue_report_reproduces_on_the_emulated_motor() -> None:
    open_loop = run_step(PARAMS, controller="open-loop", marks_per_rev=0)
    eq9 = run_step(PARAMS, controller="eq9", marks_per_rev=0)
    eq10 = run_step(PARAMS, controller="eq10", marks_per_rev=0)
    eq10_one_mark = run_step(PARAMS, controller="eq10", marks_per_rev=1)
    assert open_loop.ts2_ms == pytest.approx(171.8, abs=1.0)
    assert eq9.overshoot_pct > 30.0 and eq9.v_peak == 5.0
    assert eq10.ts2_ms == pytest.approx(34.1, abs=1.5) and eq10.v_peak < 4.5
    assert eq10_one_mark.overshoot_pct > 50.0  # the published gains oscillate with 1 mark


def test_switch_hold_meets_the_targets() -> None:
    ideal = run_step(PARAMS, marks_per_rev=0)
    assert ideal.ts2_ms <= 1.2 * ideal.ts2_bound_ms
    assert ideal.overshoot_pct <= ideal.ripple_pct + 0.1  # nothing beyond the gravity ripple
    assert abs(ideal.steady_error_pct) <= 1.0
    assert ideal.v_peak <= PARAMS.v_supply_v
    default = run_step(PARAMS)  # the parameter file's 8 marks per revolution
    assert default.overshoot_pct <= 5.0
    assert abs(default.steady_error_pct) <= 1.0
    assert default.ripple_pct < 2.0  # settled, not oscillating
    one_mark = run_step(PARAMS, marks_per_rev=1)
    assert one_mark.ripple_pct < 2.0 and one_mark.overshoot_pct <= 5.0


def test_reachable_band_for_display_and_alert_pulses() -> None:
    low, high = reachable_band_hz(PARAMS)
    assert high == pytest.approx(282.0, abs=2.0)  # §7 of the physics note
    assert 40.0 < low < 70.0
    low_alert, high_alert = reachable_band_hz(PARAMS, 0.15)
    assert low_alert < low and high_alert > high
    assert high_alert <= PARAMS.omega_max_rad_s / 6.283185307
    with pytest.raises(ValueError):
        reachable_band_hz(PARAMS, 0.002)


def _cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    parser = argparse.ArgumentParser()
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    code = args.func(args)
    return code, capsys.readouterr().out


def test_cli_step_json_and_plot(capsys: pytest.CaptureFixture[str], tmp_path) -> None:  # type: ignore[no-untyped-def]
    png = tmp_path / "step.png"
    code, out = _cli(["tactor", "step", "--marks", "0", "--json", "--plot", str(png)], capsys)
    figures = json.loads(out)
    assert code == 0 and figures["controller"] == 3
    assert figures["ts2_ms"] <= 1.2 * figures["ts2_bound_ms"]
    assert png.stat().st_size > 1000


def test_cli_identify_design_and_errors(capsys: pytest.CaptureFixture[str]) -> None:
    code, out = _cli(["tactor", "identify", "--json"], capsys)
    assert code == 0 and abs(json.loads(out)["j_kg_m2_error_pct"]) < 1.0
    code, out = _cli(["tactor", "design", "--ts-ms", "26.55", "--json"], capsys)
    assert code == 0 and json.loads(out)["kp"] == pytest.approx(354.0, rel=1e-3)
    code, out = _cli(["tactor", "step", "--controller", "pid"], capsys)
    assert code == 2 and "unknown controller" in out


def test_cli_step_on_a_plant_that_differs_from_its_model(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["tactor", "step", "--marks", "0", "--json"]
    _, out = _cli(args, capsys)
    nominal = json.loads(out)
    code, out = _cli([*args, "--plant", "c_nm=1.5"], capsys)
    worse = json.loads(out)
    # More friction than the model knows: the bound moves (a slower plant) and switch-hold
    # falls further behind it, as the robustness table of docs/tactor-control.md says.
    assert code == 0 and worse["plant"] == ["c_nm=1.5"]
    assert worse["ts2_bound_ms"] > nominal["ts2_bound_ms"]
    assert (
        worse["ts2_ms"] / worse["ts2_bound_ms"] > 1.3 > nominal["ts2_ms"] / nominal["ts2_bound_ms"]
    )
    for bad in ("x=2", "c_nm=-1", "c_nm=abc"):
        code, out = _cli([*args, "--plant", bad], capsys)
        assert code == 2 and "--plant" in out


def test_cli_design_prints_both_bands_and_the_derived_constants(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out = _cli(["tactor", "design", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["band_50ms_hz"][1] < 300 < d["band_150ms_hz"][1]
    assert d["tau_ms"] == pytest.approx(40.0, abs=0.1) and d["v_friction_v"] == 0.875
