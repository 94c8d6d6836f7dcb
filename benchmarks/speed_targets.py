"""The speed targets of ``afbdsc-nlink bench`` and the verdict on the benchmarks' results.

``verdicts(results, quick)`` judges each target the benchmarks that ran can speak to: met or
MISSED on a full run; at ``--quick`` sizes only the Panda step against Pinocchio's crba +
nonLinearEffects (timed per call), the others said why not (``NOT_JUDGED_QUICK``).
``verdict_line`` is a target as the command prints it. The targets are for a 2-core machine.
"""

from __future__ import annotations

from typing import Any

#: The speed targets on a 2-core machine.
TARGETS = {
    "panda_step_over_crba_nle_max": 15.0,
    "panda_closed_loop_steps_per_s_min": 15_000.0,
    "step_n30_over_n2_max": 6.0,
    "plain_over_ours_min": 3.0,
    "callable_over_sine_min": 0.9,
    "sweep_run_steps_per_s_min": 100_000.0,  # a 256-run Panda study, 2 cores
    "sweep_over_one_by_one_min": 5.0,
    "tune_over_sweeps_max": 1.5,  # Optuna's overhead over the same runs as plain sweeps
    # Counted by callgrind (--instructions): Panda, AFBDSC, 1 kHz, RK4.
    "panda_instructions_per_step_max": 300_000.0,  # one run
    "batch128_payload_instructions_per_run_step_max": 50_000.0,  # 128 runs with payloads
}

#: The targets that ``--quick`` sizes cannot judge, and why: what only the full bench measures.
#: The Panda step against Pinocchio's crba + nonLinearEffects is timed per call, as medians of
#: blocks of calls, at both sizes (fewer blocks at --quick), and is judged at both.
_ONE_SHORT_LOOP = (
    "one loop of 0.3 s (0.1 s for the plain one) per side: set-up and the machine's jitter "
    "dominate; the full bench takes medians of several loops of 1-5 s"
)
NOT_JUDGED_QUICK = {
    "step_n30_over_n2_per_joint": "--quick does not run the 30-joint chain",
    "panda_closed_loop_steps_per_s": _ONE_SHORT_LOOP,
    "plain_over_ours_closed_loop_min": _ONE_SHORT_LOOP,
    "callable_over_sine_reference": _ONE_SHORT_LOOP,
    "sweep_run_steps_per_s": (
        "8 runs of 50 ms cannot fill the batches and the worker processes; "
        "the full bench runs 256 runs of 2 s"
    ),
    "sweep_over_one_by_one": (
        "8 runs of 50 ms cannot fill the batches and the worker processes; "
        "the full bench runs 256 runs of 2 s"
    ),
    "tune_over_sweeps": (
        "Optuna's fixed cost dominates 2 trials of 2 plants x 0.1 s; "
        "the full bench runs 3 trials of 8 plants x 1 s"
    ),
}


def verdict(key: str, value: float | None, op: str, bound: float, quick: bool) -> dict:
    """One target: met (or MISSED) on a full run; ``judged: False`` and why at --quick."""
    verdict: dict[str, Any] = {"value": value, "target": f"{op} {bound:g}"}
    if value is None or (quick and key in NOT_JUDGED_QUICK):
        why = NOT_JUDGED_QUICK.get(key, "not measured")
        return {**verdict, "judged": False, "met": None, "why": why}
    met = {"<=": value <= bound, "<": value < bound, ">=": value >= bound}[op]
    return {**verdict, "judged": True, "met": met}


def verdicts(results: dict[str, list[dict]], quick: bool = False) -> dict[str, Any]:
    """The targets the benchmarks that ran can speak to, each judged or said why not."""
    found: list[tuple[str, float | None, str, float]] = []
    step = {r["case"]: r for r in results.get("step", [])}
    if "panda" in step:
        found.append(("panda_step_over_crba_nle", step["panda"]["step_over_crba_nle"],
                      "<=", TARGETS["panda_step_over_crba_nle_max"]))  # fmt: skip
    if "chain30" in step and "chain2" in step:
        ratio = step["chain30"]["step_us"] / step["chain2"]["step_us"]
        found.append(("step_n30_over_n2_per_joint", ratio, "<", TARGETS["step_n30_over_n2_max"]))
    elif step and quick:  # not run at this size: said so rather than left out
        found.append(("step_n30_over_n2_per_joint", None, "<", TARGETS["step_n30_over_n2_max"]))
    loop = {r["robot"]: r for r in results.get("closed_loop", [])}
    if "panda" in loop:
        found.append(("panda_closed_loop_steps_per_s", loop["panda"]["steps_per_s"],
                      ">=", TARGETS["panda_closed_loop_steps_per_s_min"]))  # fmt: skip
    if loop:
        worst = min(r["plain_over_ours"] for r in loop.values())
        found.append(("plain_over_ours_closed_loop_min", worst,
                      ">=", TARGETS["plain_over_ours_min"]))  # fmt: skip
    for r in results.get("reference", []):
        found.append(("callable_over_sine_reference", r["callable_over_sine"],
                      ">=", TARGETS["callable_over_sine_min"]))  # fmt: skip
    sweep = results.get("sweep", [])
    if sweep:
        study = sweep[0]
        found.append(("sweep_run_steps_per_s", study["run_steps_per_s"],
                      ">=", TARGETS["sweep_run_steps_per_s_min"]))  # fmt: skip
        found.append(("sweep_over_one_by_one", study["over_one_by_one"],
                      ">=", TARGETS["sweep_over_one_by_one_min"]))  # fmt: skip
    counted = {r["case"]: r for r in results.get("instructions", [])}
    if "panda" in counted:
        found.append(("panda_instructions_per_step", counted["panda"]["per_step"],
                      "<=", TARGETS["panda_instructions_per_step_max"]))  # fmt: skip
    if "batch128_payload" in counted:
        found.append(("batch128_payload_instructions_per_run_step",
                      counted["batch128_payload"]["per_run_step"], "<=",
                      TARGETS["batch128_payload_instructions_per_run_step_max"]))  # fmt: skip
    tune = results.get("tune", [])
    if len(tune) > 1:
        found.append(("tune_over_sweeps", tune[1]["tune_over_sweeps"],
                      "<=", TARGETS["tune_over_sweeps_max"]))  # fmt: skip
    return {key: verdict(key, value, op, bound, quick) for key, value, op, bound in found}


def verdict_line(key: str, v: dict) -> str:
    """A target as printed: its value, the target, and met, MISSED or why it is not judged."""
    value = "" if v["value"] is None else f"{v['value']:10.3g}"
    head = f"{key:>34}: {value:>10}  (target {v['target']})"
    if not v["judged"]:
        return f"{head} not judged at --quick size ({v['why']})"
    return f"{head} {'met' if v['met'] else 'MISSED'}"
