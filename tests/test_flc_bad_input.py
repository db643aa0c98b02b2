"""Bad input never raises and never passes as a real value: both builds, same contract."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from tactile_hil.config.loader import CONFIG_ROOT
from tactile_hil.logic.flc import FlcDefinition, load_flc
from tactile_hil.logic.flc.compiled import CompiledFlc
from tactile_hil.model import FlcInputs, FlcOutput

LEVEL = FlcInputs(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def without_bank_limit_rule() -> FlcDefinition:
    """The paper definition minus rule 20 (bank L -> SLT): a bank limit then fires no side rule."""
    data = yaml.safe_load((CONFIG_ROOT / "flc" / "paper.yaml").read_text())
    data["rules"] = [r for r in data["rules"] if r["if"] != "bank is L"]
    return FlcDefinition.model_validate(data)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("field", ["gamma_deg", "turn_rate_dps", "envelope_prox", "gamma_prox"])
def test_nonfinite_input_gives_counted_safe_output(field: str, bad: float) -> None:
    flc = CompiledFlc(load_flc())
    inputs = FlcInputs(**{**{f: 0.0 for f in FlcInputs.__dataclass_fields__}, field: bad})
    out = flc.evaluate(inputs)
    assert out == FlcOutput(4.5, 4.5, 25.0, fallback=True)
    assert flc.stats.nonfinite_inputs == 1 and flc.stats.evaluations == 1
    row = np.array([[getattr(inputs, f) for f in FlcInputs.__dataclass_fields__]])
    assert flc.evaluate_batch(row).tolist() == [[4.5, 4.5, 25.0]]
    assert flc.stats.nonfinite_inputs == 2


def test_out_of_universe_is_clamped_and_counted() -> None:
    flc = CompiledFlc(load_flc())
    edge = flc.evaluate(FlcInputs(10.0, -8.0, 0.0, 0.0, 0.0, 0.0))
    beyond = flc.evaluate(FlcInputs(25.0, -30.0, -0.2, -1.0, -3.0, -0.5))
    assert beyond == edge and not beyond.fallback
    assert flc.stats.clamped_inputs == 1
    flc.evaluate_batch(np.array([[25.0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]]))
    assert flc.stats.clamped_inputs == 2
    assert flc.stats.as_dict() == {
        "evaluations": 4,
        "nonfinite_inputs": 0,
        "clamped_inputs": 2,
        "no_rule_fired": 0,
    }


def test_no_rule_fired_gives_fallback_for_that_output_only() -> None:
    flc = CompiledFlc(without_bank_limit_rule())
    out = flc.evaluate(FlcInputs(3.0, 2.0, 0.0, 0.0, 1.0, 0.0))
    assert out.fallback and out.side == 4.5
    assert 6.0 < out.vertical < 7.0  # gamma 3 still shows between VAT1 and VAT2
    assert flc.stats.no_rule_fired == 1
    batch = flc.evaluate_batch(np.array([[3.0, 2.0, 0.0, 0.0, 1.0, 0.0]]))
    assert batch[0, 1] == 4.5 and batch[0, 0] == pytest.approx(out.vertical, abs=1e-12)
    assert flc.stats.no_rule_fired == 2
    assert not flc.evaluate(LEVEL).fallback


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_reference_has_the_same_contract() -> None:
    from tactile_hil.logic.flc.reference import ReferenceFlc

    ref = ReferenceFlc(without_bank_limit_rule())
    out = ref.evaluate(FlcInputs(3.0, 2.0, 0.0, 0.0, 1.0, 0.0))  # scikit-fuzzy: KeyError
    assert out.fallback and out.side == 4.5
    assert ref.evaluate(FlcInputs(math.nan, 0, 0, 0, 0, 0)).fallback
    # Array mode: one row with no side rule would fail the whole chunk in scikit-fuzzy.
    rows = np.array([[3.0, 2.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    got = ref.evaluate_batch(rows)
    assert got[0, 1] == 4.5 and got[1, 1] == pytest.approx(4.5, abs=1e-9)
