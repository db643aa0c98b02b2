"""The FLC definition loader: the paper file loads, and each kind of mistake names its key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from tactile_hil.config.loader import CONFIG_ROOT
from tactile_hil.errors import ConfigError
from tactile_hil.logic.flc import load_flc
from tactile_hil.logic.flc.compiled import CompiledFlc, dnf
from tactile_hil.logic.flc.definition import And, FlcDefinition, Is, Or, parse_condition

PAPER = CONFIG_ROOT / "flc" / "paper.yaml"


def test_paper_definition_matches_the_reading() -> None:
    d = load_flc()
    assert list(d.inputs) == ["gamma", "turn", "env", "pitch", "bank", "glim"]
    assert len(d.inputs["gamma"].terms) == 9 and len(d.inputs["turn"].terms) == 9
    assert all(len(d.inputs[n].terms) == 2 for n in ("env", "pitch", "bank", "glim"))
    assert len(d.outputs["vertical"].terms) == 10 and len(d.outputs["side"].terms) == 10
    assert len(d.outputs["freq"].terms) == 6
    assert d.outputs["freq"].universe == (25.0, 320.0)
    assert len(d.rules) == 33
    assert d.inputs["gamma"].terms["NBG"] == (-8.0, -6.0, -6.0, -4.0)


def test_side_sign_left_turn_lights_left_terms() -> None:
    # turn_rate_dps is positive turning right: negative turn rate must reach LST terms.
    d = load_flc()
    side_rules = {r.consequent().term: r.condition() for r in d.rules if "turn is" in r.if_}
    first = side_rules["LST4"]
    assert isinstance(first, And) and Is("turn", "NVBT") in first.items
    rst8 = side_rules["RST8"]
    assert isinstance(rst8, And) and Is("turn", "PVBT") in rst8.items


def test_parse_precedence_and_dnf() -> None:
    e = parse_condition("(g is A or g is B) and e is NL or p is L")
    assert e == Or((And((Or((Is("g", "A"), Is("g", "B"))), Is("e", "NL"))), Is("p", "L")))
    conj = dnf(e)
    assert sorted(sorted(f"{i.var}.{i.term}" for i in c) for c in conj) == [
        ["e.NL", "g.A"],
        ["e.NL", "g.B"],
        ["p.L"],
    ]


def _broken(tmp_path: Path, edit: object) -> Path:
    data = yaml.safe_load(PAPER.read_text())
    assert callable(edit)
    edit(data)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _set(d: dict[str, object], keys: list[str], value: object) -> None:
    node: object = d
    for k in keys[:-1]:
        node = node[k] if isinstance(node, dict) else node[int(k)]  # type: ignore[index]
    if isinstance(node, dict):
        node[keys[-1]] = value
    else:
        node[int(keys[-1])] = value  # type: ignore[index]


@pytest.mark.parametrize(
    ("keys", "value", "key", "reason"),
    [
        (["inputs", "gamma", "terms", "ZG"], [-1.85, 0.5, 0.2, 1.85], "inputs.gamma", "a <= b"),
        (["inputs", "gamma", "universe"], [-14, 10], "inputs.gamma", "no term covers -14"),
        (["inputs", "gamma", "terms", "ZG"], [-1.855, 0, 1.85], "inputs.gamma", "off the"),
        (["inputs", "gamma", "terms", "ZG"], [0, 0, 1.85], "inputs.gamma", "vertical edge"),
        (["inputs", "gamma", "source"], "gamma", "inputs.gamma.source", "FlcInputs"),
        (["inputs", "gamma", "universe"], [5, -5], "inputs.gamma", "lo < hi"),
        (["outputs", "freq", "fallback"], 10, "outputs.freq", "outside the universe"),
        (["rules", "3", "if"], "gamma is NSG and", "rules[3].if", "ends too early"),
        (["rules", "3", "if"], "gama is NSG", "rules[3].if", "unknown input 'gama'"),
        (["rules", "3", "if"], "gamma is NSGX", "rules[3].if", "no term 'NSGX'"),
        (["rules", "3", "then"], "vertical is XYZ", "rules[3].then", "no term 'XYZ'"),
        (["rules", "3", "then"], "gamma is NSG", "rules[3].then", "unknown output"),
        (["rules", "3", "colour"], "red", "rules[3].colour", "unknown key"),
    ],
)
def test_mistakes_name_file_key_and_reason(
    tmp_path: Path, keys: list[str], value: object, key: str, reason: str
) -> None:
    path = _broken(tmp_path, lambda d: _set(d, keys, value))
    with pytest.raises(ConfigError) as info:
        load_flc(str(path))
    err = info.value
    assert err.path == str(path)
    assert err.key == key
    assert reason in err.reason


def test_output_without_rules_is_rejected(tmp_path: Path) -> None:
    def drop_freq_rules(d: dict[str, list[dict[str, str]]]) -> None:
        d["rules"] = [r for r in d["rules"] if not r["then"].startswith("freq")]

    with pytest.raises(ConfigError) as info:
        load_flc(str(_broken(tmp_path, drop_freq_rules)))
    assert info.value.key == "outputs.freq"


def test_builds_check_an_in_memory_definition() -> None:
    data = yaml.safe_load(PAPER.read_text())
    data["rules"][5]["if"] = "gamma is PSG and speed is NL"
    defn = FlcDefinition.model_validate(data)  # structure is fine; the reference is not
    with pytest.raises(ConfigError) as info:
        CompiledFlc(defn)
    assert info.value.key == "rules[5].if" and "unknown input 'speed'" in info.value.reason
    assert info.value.path == "<flc definition 'paper'>"
