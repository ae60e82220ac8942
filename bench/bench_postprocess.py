"""The work around the NLP on long climbs: building the plan from a solution and verifying it independently.

The climb is scenarios/long_zigzag.toml with ``[terrain] repeat = 140`` (280 segments: the climb the batching
of the post-processing was measured on), solved once per length; then `planner.plan.document.plan_from_solution` (the
plan's margins, strong margins, internal forces and timing) and `planner.verify.knots.verify_plan` (every check of
`climb verify`) run on that solution, each the median of 3 runs, and the row is their sum.

Targets: a fifth of what the same two steps took before they were batched, measured on the development machine
with this module (7.9 s at 16 swings, 54 s at 64 swings; a shared 2-core machine, so times drift by tens of per
cent between runs).
"""

import re
import tempfile
from pathlib import Path

import planner.inputs.scenario
from bench.harness import at_most, median_seconds
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution
from planner.verify.knots import verify_plan

ROOT = Path(__file__).resolve().parent.parent
LONG = ROOT / "scenarios" / "long_zigzag.toml"
REPEAT = 140                      # terrain pattern repeats: 280 segments, enough for 64 swings
BEFORE = {16: 7.9, 64: 54.0}      # [s] plan_from_solution + verify_plan before batching (module docstring)


def _scenario(swings, folder):
    text = re.sub(r"(?m)^repeat = \d+", f"repeat = {REPEAT}", LONG.read_text())
    path = Path(folder) / f"long_zigzag_{REPEAT}.toml"
    path.write_text(text)
    return load_scenario(path, swings=swings)


def _postprocess_row(swings, folder):
    solution = solve(_scenario(swings, folder))
    status = "optimal" if solution.success else "feasible"
    built = median_seconds(lambda: plan_from_solution(solution, status=status), repeat=3, number=1)
    plan = plan_from_solution(solution, status=status)
    checked = median_seconds(lambda: verify_plan(plan), repeat=3, number=1)
    knots = sum(len(phase.knots) for phase in plan.phases)
    return at_most(f"plan_from_solution + verify_plan, {swings} swings", built + checked, "s", BEFORE[swings] / 5,
                   note=f"{knots} knots: plan {built:.3f} s + verify {checked:.3f} s (medians of 3); "
                        f"{BEFORE[swings]:g} s before batching")


def run():
    assert planner.inputs.scenario.MAX_SWINGS >= max(BEFORE)
    with tempfile.TemporaryDirectory() as folder:
        return [_postprocess_row(swings, folder) for swings in sorted(BEFORE)]


if __name__ == "__main__":
    for row in run():
        print(row)
