"""Run settings: precedence command line > environment > file > defaults, and clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from tactile_hil.errors import ConfigError
from tactile_hil.settings import RunSettings, resolve_settings


def test_defaults_are_the_embedded_default() -> None:
    s = resolve_settings({}, None, environ={})
    assert (s.source, s.aircraft, s.scenario, s.tcu, s.speed) == (
        "jsbsim",
        "c172p",
        "paper",
        "fake",
        1.0,
    )


def test_precedence_cli_over_env_over_file(tmp_path: Path) -> None:
    f = tmp_path / "run.yaml"
    f.write_text("speed: 3\naircraft: pa28\nscenario: high-g\n")
    env = {"TACTILE_HIL_SPEED": "5", "TACTILE_HIL_AIRCRAFT": "f16"}
    s = resolve_settings({"speed": 7.0, "aircraft": None}, f, environ=env)
    assert s.speed == 7.0  # command line wins
    assert s.aircraft == "f16"  # environment beats the file
    assert s.scenario == "high-g"  # the file beats the default


def test_typo_in_file_names_file_and_key(tmp_path: Path) -> None:
    f = tmp_path / "run.yaml"
    f.write_text("sped: 3\n")
    with pytest.raises(ConfigError) as err:
        resolve_settings({}, f, environ={})
    assert str(f) in str(err.value)
    assert "sped" in str(err.value)
    assert "unknown key" in str(err.value)


def test_bad_env_value_names_the_variable() -> None:
    with pytest.raises(ConfigError) as err:
        resolve_settings({}, None, environ={"TACTILE_HIL_SPEED": "-1"})
    assert "TACTILE_HIL_SPEED" in str(err.value)
    assert err.value.key == "speed"


def test_bad_cli_value_names_the_command_line() -> None:
    with pytest.raises(ConfigError) as err:
        resolve_settings({"source": "flightgear"}, None, environ={})
    assert err.value.path == "command line"
    assert err.value.key == "source"


def test_model_is_frozen() -> None:
    s = RunSettings()
    with pytest.raises(ValueError):
        s.speed = 2.0  # type: ignore[misc]


def test_annotated_example_lists_every_key_with_its_default() -> None:
    import yaml

    from tactile_hil.config.loader import CONFIG_ROOT

    path = CONFIG_ROOT / "run.example.yaml"
    data = yaml.safe_load(path.read_text())
    assert set(data) == set(RunSettings.model_fields)
    example = resolve_settings({}, path, environ={})
    assert example == RunSettings()  # the example shows the defaults
