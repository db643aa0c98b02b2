"""``--aircraft auto``'s pure parts: the ``match:`` lists, matching X-Plane's identity to a
file, and the fallback profile from X-Plane's own V-speeds."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from tactile_hil.config import profiles
from tactile_hil.config.aircraft import load_aircraft
from tactile_hil.config.profiles import (
    ReportedLimits,
    acf_file_name,
    choose_aircraft,
    fallback_profile,
    load_fleet,
    match_aircraft,
)
from tactile_hil.errors import ConfigError

C172_PATH = "Aircraft/Laminar Research/Cessna 172 SP/Cessna_172SP.acf"


def test_every_shipped_file_but_generic_claims_something() -> None:
    fleet = load_fleet()
    assert {a.name for a in fleet} >= {"c172p", "c182", "f16"}
    assert all(a.match for a in fleet)
    assert load_aircraft("generic").match == ()


@pytest.mark.parametrize(
    ("icao", "path", "want"),
    [
        ("C172", "", "c172p"),
        ("c172", "", "c172p"),  # case does not matter
        ("", C172_PATH, "c172p"),
        ("", "Aircraft\\Laminar Research\\Cessna 172 SP\\CESSNA_172SP_G1000.acf", "c172p"),
        ("F16", "Aircraft/Fighters/Viper/F-16C.acf", "f16"),
        ("C182", "Aircraft/x/Cessna_182T.acf", "c182"),
        # The .acf name names the model: it wins over the author's ICAO entry.
        ("C172", "Aircraft/x/Cessna_182T.acf", "c182"),
        ("B738", "Aircraft/Laminar Research/Boeing 737-800/b738.acf", None),
        ("", "", None),
    ],
)
def test_matching_picks_the_file_that_names_the_aircraft(
    icao: str, path: str, want: str | None
) -> None:
    found = match_aircraft(load_fleet(), icao, path)
    assert (found.name if found else None) == want


def test_file_name_from_either_slash() -> None:
    assert acf_file_name(C172_PATH) == "Cessna_172SP.acf"
    assert acf_file_name("C:\\X-Plane 12\\Aircraft\\a\\b.acf") == "b.acf"
    assert acf_file_name("") == ""


@pytest.mark.parametrize(
    ("entry", "reason"),
    [
        ("Cessna 172", "neither an ICAO type code"),
        ("c172", "neither an ICAO type code"),  # ICAO codes are written in capitals
        ("C17234", "neither an ICAO type code"),
        ("Laminar/Cessna_172SP.acf", "not a folder"),
        ("", "neither an ICAO type code"),
    ],
)
def test_a_bad_match_entry_is_a_config_error_naming_file_key_reason(
    tmp_path: Path, entry: str, reason: str
) -> None:
    text = (profiles.CONFIG_ROOT / "aircraft" / "c172p.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace('match: ["C172", ', f'match: ["C172", "{entry}", '))
    with pytest.raises(ConfigError) as err:
        load_aircraft(str(bad))
    line = str(err.value)
    assert line.startswith(f"{bad}: match[1]: ") and reason in line
    assert "\n" not in line


def test_the_command_line_says_it_in_one_line_and_exits_2(tmp_path: Path) -> None:
    text = (profiles.CONFIG_ROOT / "aircraft" / "c172p.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace('"Cessna_172*.acf"', '"Cessna 172"'))
    done = subprocess.run(
        [sys.executable, "-m", "tactile_hil.cli", "explain", "--aircraft", str(bad)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{bad}: match[1]:" in lines[0], done.stderr


def test_two_files_claiming_one_code_is_a_config_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "aircraft"
    folder.mkdir()
    text = (profiles.CONFIG_ROOT / "aircraft" / "c172p.yaml").read_text()
    (folder / "a.yaml").write_text(text)
    (folder / "b.yaml").write_text(text.replace('"Cessna_172*.acf"', '"X*.acf"'))
    monkeypatch.setattr(profiles, "CONFIG_ROOT", tmp_path)
    with pytest.raises(ConfigError, match=r"b\.yaml: match\[0\]: 'C172' is claimed by a\.yaml"):
        load_fleet()


def test_fallback_takes_xplane_speeds_and_derives_the_rest() -> None:
    generic = load_aircraft("generic")
    reported = ReportedLimits(
        vne_kt=250.0, vs_kt=70.0, vso_kt=61.0, vfe_kt=150.0, n_pos_g=3.8, n_neg_g=1.52
    )
    profile, alerts = fallback_profile(generic, reported)
    assert alerts == ()
    assert (profile.vne_kt, profile.vs_kt, profile.n_pos_g, profile.n_neg_g) == (
        250.0, 70.0, 3.8, -1.52,
    )  # fmt: skip
    assert profile.vs_inverted_kt == pytest.approx(70.0 / math.sqrt(0.65))
    assert profile.k_per_s == generic.k_per_s and profile.bank_max_deg == generic.bank_max_deg


def test_fallback_alerts_for_each_missing_needed_value() -> None:
    generic = load_aircraft("generic")
    profile, alerts = fallback_profile(generic, ReportedLimits(vne_kt=250.0, vs_kt=0.0))
    assert profile.vne_kt == 250.0 and profile.vs_kt == generic.vs_kt
    assert len(alerts) == 3  # acf_Vs (0: not entered), acf_Gpos, acf_Gneg
    assert any("acf_Vs:" in a for a in alerts) and any("acf_Gneg" in a for a in alerts)


def test_fallback_with_limits_that_do_not_fit_is_the_generic_file() -> None:
    generic = load_aircraft("generic")
    profile, alerts = fallback_profile(generic, ReportedLimits(vne_kt=50.0, vs_kt=70.0))
    assert profile == generic
    assert "do not fit together" in alerts[-1]


def test_choose_says_why() -> None:
    fleet, generic = load_fleet(), load_aircraft("generic")
    matched = choose_aircraft(fleet, generic, "C172", C172_PATH, ReportedLimits())
    assert (matched.how, matched.aircraft.name, matched.warnings) == ("matched", "c172p", ())
    other = choose_aircraft(fleet, generic, "B738", "A/b738.acf", ReportedLimits(vne_kt=340.0))
    assert other.how == "fallback" and other.aircraft.vne_kt == 340.0
    assert "B738" in other.warnings[0] and "b738.acf" in other.warnings[0]
    assert other.summary()["alerts"] == list(other.alerts) and other.alerts


def test_auto_is_the_default_with_xplane_and_a_named_file_wins() -> None:
    from tactile_hil.settings import resolve_settings

    assert resolve_settings({"source": "xplane"}, environ={}).aircraft == "auto"
    assert resolve_settings({"source": "jsbsim"}, environ={}).aircraft == "c172p"
    named = resolve_settings({"source": "xplane", "aircraft": "f16"}, environ={})
    assert named.aircraft == "f16"
    with pytest.raises(ConfigError, match=r"command line: aircraft: auto needs source xplane"):
        resolve_settings({"source": "jsbsim+xplane", "aircraft": "auto"}, environ={})
