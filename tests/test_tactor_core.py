"""The compiled bank core against the Python reference it mirrors (tactile_hil/tactor/core.py).

The laws must agree bit for bit (the controller vectors), and a 16-motor bank must run the
same trajectories: speeds and angles within 1e-9 (the plant's matrix products may sum in
another order), encoder stamps and, with an encoder, every law state exactly equal.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_hil.tactor import _core, vectors
from tactile_hil.tactor.bank import TactorBank
from tactile_hil.tactor.control import AGE_MARGIN, LawConstants, LawState, law_step
from tactile_hil.tactor.core import law_constants
from tactile_hil.tactor.params import TactorParams, load_tactor_params

PARAMS = load_tactor_params()
# Gravity stronger than friction: a motor at rest under 0 V swings (and may turn backwards).
SWINGING = dataclasses.replace(PARAMS, m_kg=PARAMS.m_kg * 6.0)
N = 16
SOURCE = Path(__file__).resolve().parents[1] / "tactile_hil" / "tactor" / "_core.c"


def test_the_golden_vectors_replay_bit_identically_through_the_compiled_laws() -> None:
    doc = json.loads(vectors.VECTORS_PATH.read_text(encoding="utf-8"))
    k = LawConstants(**{f: doc["constants"][f] for f in LawConstants.__slots__})
    rows = 0
    for case in doc["cases"]:
        state = compiled = LawState()
        for target, measured, age, *_ in case["steps"]:
            args = (case["controller"], case["kp"], case["ki"])
            state = law_step(*args, k, target, measured, age, state)
            compiled = LawState._make(
                _core.law_step(*args, law_constants(k), AGE_MARGIN, target, measured, age, compiled)
            )
            assert compiled == state, (case["name"], rows)
            rows += 1
    assert rows > 500


def _pair(params: TactorParams, marks: int, controller: int, substeps: int) -> list[TactorBank]:
    theta0 = np.linspace(0.0, 6.2, N)
    return [
        TactorBank(
            params,
            n=N,
            marks_per_rev=marks,
            controller=controller,
            theta0_rad=theta0,
            substeps=substeps,
            reference=reference,
        )
        for reference in (False, True)
    ]


def _assert_same(compiled: TactorBank, reference: TactorBank, exact_laws: bool) -> None:
    c, r = compiled._core, reference._core
    np.testing.assert_allclose(compiled.true_rad_s, reference.true_rad_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(c.omega_grid, r.omega_grid, rtol=0, atol=1e-9)
    np.testing.assert_allclose(c.theta_grid, r.theta_grid, rtol=0, atol=1e-9)
    for a, b in zip(c.edge_stamps, r.edge_stamps, strict=True):
        assert a.tobytes() == b.tobytes()
    if exact_laws:  # the sensor reads whole µs stamps: the laws see the same inputs
        assert compiled.law_states == reference.law_states
        assert compiled.measured_rad_s.tobytes() == reference.measured_rad_s.tobytes()
        assert compiled.measured_age_s.tobytes() == reference.measured_age_s.tobytes()
    else:  # an ideal sensor reads the plant's speed, itself within 1e-9
        for a, b in zip(compiled.law_states, reference.law_states, strict=True):
            assert a == pytest.approx(b, rel=1e-9, abs=1e-9)
    assert compiled.drive_v == pytest.approx(reference.drive_v, rel=1e-9, abs=1e-9)


# One segment: a target per motor (0 = off) for a number of ms; long rests let motors stop.
SPEEDS = st.sampled_from([0.0, 0.0, 150.0, 400.0, 700.0, 1000.0, 1500.0, 2500.0])
SEGMENT = st.tuples(st.lists(SPEEDS, min_size=N, max_size=N), st.integers(1, 120))


@settings(max_examples=24, deadline=None, derandomize=True)
@given(
    controller=st.integers(0, 3),
    marks=st.sampled_from([0, 1, 4, 8]),
    substeps=st.sampled_from([5, 10, 20]),
    sticks=st.booleans(),
    segments=st.lists(SEGMENT, min_size=2, max_size=6),
    switch_to=st.integers(0, 3),
)
def test_the_compiled_bank_runs_the_reference_trajectories(
    controller: int,
    marks: int,
    substeps: int,
    sticks: bool,
    segments: list[tuple[list[float], int]],
    switch_to: int,
) -> None:
    params = PARAMS if sticks else SWINGING
    compiled, reference = _pair(params, marks, controller, substeps)
    for number, (targets, ms) in enumerate([*segments, ([0.0] * N, 150)]):
        if number == len(segments) // 2:  # a PARAMS mid-run clears the law memory
            for bank in (compiled, reference):
                bank.set_controller(switch_to, 200.0, 20000.0)
        compiled.advance(targets, ms * 1e-3)  # many ticks in one call
        for _ in range(ms):
            reference.advance(targets, 1e-3)
        _assert_same(compiled, reference, exact_laws=marks > 0)
    if sticks:  # the final rest brought every motor to a stop
        assert not np.count_nonzero(compiled.true_rad_s)


@pytest.mark.parametrize("sticks", [True, False])
@pytest.mark.parametrize("substeps", [5, 10, 20])
@pytest.mark.parametrize("marks", [0, 1, 4, 8])
def test_pulses_spin_downs_and_break_aways_on_every_controller(
    marks: int, substeps: int, sticks: bool
) -> None:
    # Every combination the sweep may draw seldom, each for certain: from rest to the top
    # of the band (break-away), a pulse train, spin-downs to rest, all four controllers.
    for controller in range(4):
        compiled, reference = _pair(PARAMS if sticks else SWINGING, marks, controller, substeps)
        for targets, ms in (([2500.0] * N, 30), ([700.0, 0.0] * 8, 60), ([0.0] * N, 200)):
            compiled.advance(targets, ms * 1e-3)
            reference.advance(targets, ms * 1e-3)
            _assert_same(compiled, reference, exact_laws=marks > 0)
        assert compiled.law_states[0].drive_v == 0.0
        if sticks:
            assert not np.count_nonzero(compiled.true_rad_s)


def test_the_extension_is_built_beside_its_source() -> None:
    # `pip install -e .` builds it in place, where `import` finds it.
    assert Path(_core.__file__).parent == SOURCE.parent


def test_the_c_source_compiles_without_a_warning() -> None:
    cc = shutil.which("gcc") or shutil.which("cc")
    assert cc is not None, "a C compiler builds tactile_hil.tactor._core"
    include = sysconfig.get_paths()["include"]
    flags = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off", "-fsyntax-only"]
    result = subprocess.run(
        [cc, *flags, f"-I{include}", str(SOURCE)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr


def test_an_unbuilt_core_says_how_to_build_it() -> None:
    from tactile_hil.errors import compiled

    built = r"make \.venv/\.installed.*tactile_hil/nowhere/_core\.c"
    with pytest.raises(ImportError, match=built), compiled("tactile_hil.nowhere._core"):
        import tactile_hil.nowhere._core  # type: ignore[import-not-found]  # noqa: F401
