"""Aircraft files: every shipped file loads, the annotated example names every key, and
mistakes are reported with file, key and reason."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from pydantic import BaseModel

from tactile_hil.config.aircraft import AircraftConfig, load_aircraft
from tactile_hil.config.loader import CONFIG_ROOT
from tactile_hil.errors import ConfigError

EXAMPLE = CONFIG_ROOT / "example.yaml"


def _keys(model: type[BaseModel], prefix: str = "") -> set[str]:
    out: set[str] = set()
    for name, info in model.model_fields.items():
        ann: Any = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            out |= _keys(ann, f"{prefix}{name}.")
        else:
            out.add(prefix + name)
    return out


def _yaml_keys(data: dict[str, Any], prefix: str = "") -> set[str]:
    out: set[str] = set()
    for key, value in data.items():
        if isinstance(value, dict):
            out |= _yaml_keys(value, f"{prefix}{key}.")
        else:
            out.add(prefix + key)
    return out


@pytest.mark.parametrize("name", sorted(p.stem for p in (CONFIG_ROOT / "aircraft").glob("*.yaml")))
def test_shipped_aircraft_load(name: str) -> None:
    ac = load_aircraft(name)
    assert ac.name == name
    assert ac.vs_kt < ac.initial.ias_kt < ac.vne_kt


def test_default_aircraft_is_c172p() -> None:
    assert load_aircraft().jsbsim_model == "c172p"


def test_example_names_every_key_and_loads() -> None:
    data = yaml.safe_load(EXAMPLE.read_text())
    assert _yaml_keys(data) == _keys(AircraftConfig)
    assert isinstance(load_aircraft(str(EXAMPLE)), AircraftConfig)


def test_example_defaults_match_the_code() -> None:
    # Keys with defaults show them: loading the example equals loading it without them.
    data = yaml.safe_load(EXAMPLE.read_text())
    required = {k: data[k] for k in data if AircraftConfig.model_fields[k].is_required()}
    required["initial"] = {"ias_kt": data["initial"]["ias_kt"]}
    assert AircraftConfig.model_validate(required) == AircraftConfig.model_validate(data)


def test_errors_name_file_key_and_reason(tmp_path: Path) -> None:
    text = EXAMPLE.read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("vne_kt: 158", "vne_kt: -1"))
    with pytest.raises(ConfigError) as info:
        load_aircraft(str(bad))
    assert str(bad) in str(info.value) and info.value.key == "vne_kt"
    bad.write_text(text.replace("vs_kt: 48", "vs_kt: 200"))
    with pytest.raises(ConfigError) as info:
        load_aircraft(str(bad))
    assert "vs_kt" in info.value.reason and "vne_kt" in info.value.reason
    bad.write_text(text.replace("  nz_g: 0.5", "  nz_gg: 0.5"))
    with pytest.raises(ConfigError) as info:
        load_aircraft(str(bad))
    assert info.value.key == "bands.nz_gg" and "unknown key" in info.value.reason
