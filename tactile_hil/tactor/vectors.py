"""Reference vectors of the four controllers for the C firmware.

Written to tests/vectors/tactor-controller.json.

Each case is a closed-loop run of one controller on the emulated tactor (parameter set A, on
the bank's Python reference core: the vectors come from the readable code), recorded tick by
tick: the inputs of :func:`tactile_hil.tactor.control.law_step` (target, measured speed, its
age) and what it returned (drive voltage and the controller state after the step). A port
replays the inputs in order from a zero state and compares. Regenerate with ``python -m
tactile_hil.tactor.vectors`` (the test suite checks the file is current).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from tactile_hil.tactor.bank import CONTROL_PERIOD_S, TactorBank
from tactile_hil.tactor.control import (
    AGE_MARGIN,
    CONTROLLERS,
    KI_SCALE_POWER,
    PAPER_KI,
    PAPER_KP,
    LawConstants,
)
from tactile_hil.tactor.params import TactorParams, load_tactor_params

VECTORS_PATH = Path(__file__).resolve().parents[2] / "tests" / "vectors" / "tactor-controller.json"
# Target schedule (rad/s, ms): a step up, a step down, off, and a pulse again (the learned
# correction of switch-hold carries over), as the rhythm scheduler produces them.
SCHEDULE: tuple[tuple[float, int], ...] = ((700.0, 40), (300.0, 30), (0.0, 10), (700.0, 20))
# One row per control tick: the inputs of law_step, then its outputs (state after the step).
COLUMNS = (
    "target_rad_s",
    "measured_rad_s",
    "age_s",
    "dt_s",
    "drive_v",
    "integ",
    "hold",
    "omega_hat_rad_s",
)
TOLERANCE_V = 1e-3  # float32 C against float64 Python; a Q16.16 port should allow 0.02 V
TOLERANCE_REL = 1e-4  # for the state values (integral, estimate), relative to max(1, |x|)


def _case(params: TactorParams, controller: int, marks: int) -> dict[str, Any]:
    bank = TactorBank(params, n=1, marks_per_rev=marks, controller=controller, reference=True)
    steps: list[list[float]] = []
    for target, ms in SCHEDULE:
        for _ in range(ms):
            bank.advance(np.array([target]), CONTROL_PERIOD_S)
            st = bank.law_states[0]
            row = [target, bank.measured_rad_s[0], bank.measured_age_s[0], CONTROL_PERIOD_S]
            row += [st.drive_v, st.integ, st.hold, st.omega_hat_rad_s]
            steps.append([float(f"{x:.12g}") for x in row])
    name = next(n for n, i in CONTROLLERS.items() if i == controller)
    return {
        "controller": controller,
        "name": name,
        "kp": bank.kp,
        "ki": bank.ki,
        "marks_per_rev": marks,
        "steps": steps,
    }


def generate(params: TactorParams | None = None) -> dict[str, Any]:
    """Build the vector document (a JSON-ready dict) for ``params`` (default set A)."""
    params = load_tactor_params() if params is None else params
    k = LawConstants.from_params(params, CONTROL_PERIOD_S)
    cases = [_case(params, cid, 0) for cid in CONTROLLERS.values()]
    cases += [_case(params, cid, params.marks_per_rev) for cid in (2, 3)]
    return {
        "about": "tactile_hil.tactor.control.law_step, replayed in order from a zero state; "
        "see docs/tactor-control.md for the arithmetic",
        "columns": list(COLUMNS),
        "tolerance_v": TOLERANCE_V,
        "tolerance_state_rel": TOLERANCE_REL,
        "constants": {
            "inv_gain_v_s_per_rad": k.inv_gain_v_s_per_rad,
            "v_friction_v": k.v_friction_v,
            "tau_s": k.tau_s,
            "v_max_v": k.v_max_v,
            "dt_s": k.dt_s,
            "decay": k.decay,
            "age_margin": AGE_MARGIN,
            "ki_scale_power": KI_SCALE_POWER,
            "paper_kp": PAPER_KP,
            "paper_ki": PAPER_KI,
        },
        "cases": cases,
    }


def render(doc: dict[str, Any]) -> str:
    """The file's exact text: one line per step, so that diffs and C converters stay simple."""
    head = {key: value for key, value in doc.items() if key != "cases"}
    lines = ["{", *(f" {json.dumps(k)}: {json.dumps(v)}," for k, v in sorted(head.items()))]
    lines.append(' "cases": [')
    for i, case in enumerate(doc["cases"]):
        meta = {key: value for key, value in case.items() if key != "steps"}
        lines.append("  {" + json.dumps(meta)[1:-1] + ', "steps": [')
        rows = [f"   {json.dumps(row)}" for row in case["steps"]]
        lines.append(",\n".join(rows))
        lines.append("  ]}" + ("," if i < len(doc["cases"]) - 1 else ""))
    lines += [" ]", "}"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the vectors to the path given, or to tests/vectors/tactor-controller.json."""
    args = sys.argv[1:] if argv is None else argv
    path = Path(args[0]) if args else VECTORS_PATH
    path.write_text(render(generate()), encoding="utf-8")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
