"""climb verify PLAN [--scenario FILE [--steps N]] [--all | --json]: re-check a plan file, independently of
the optimizer that made it.

Every knot is checked again with the paper's models, not with the optimizer's own
numbers: robust frictional equilibrium for the four corners of the disturbance box
(Or & Rimon Thm. 1-2), the three-leg multipliers, the two-leg equilibrium line and
kappa_G at liftoff, the bounded-sliding cone during each swing (Rimon et al. Thm. 1,
eq. 20, Lemma 6.2), footholds on their segments, reach and clearances, the motion
between knots and the touchdown instants, and a timed plan's trajectory. The values
the file stores for the viewer and the figures (forces, multipliers, kappa_G,
margins, predicted sliding) must equal their recomputation, and so must the cost
and its named terms, recomputed from the plan's knots. A condition fails when it
is violated by more than the tolerance 1e-6 (metres, weight-relative or cost units).

The report groups the violations by condition and phase: how many, at which knots,
the worst amount and what it is; --all lists every violation on its own line, and
--json prints the whole report (every violation, the smallest slack of every
condition) as JSON.

Without --scenario the checks trust the scenario embedded in the plan, and the
report says so. With --scenario FILE they run against your scenario file instead
(--steps N overrides its gait.swings, as for climb plan --steps N), and the report
lists every difference between the plan's copy and the file (key, plan value, file
value).
"""

import argparse
import dataclasses
import json

from planner.commands.plan import _positive
from planner.inputs.scenario import load_scenario
from planner.plan.reader import read_plan
from planner.verify.knots import TOL, verify_plan

EXIT_VIOLATIONS = 1
EXIT_STATUS = """exit status: 0 every condition holds; 1 some condition fails (the report lists the violations);
2 the plan or the scenario file is not readable or invalid, or the options cannot be used together."""


def register(subparsers):
    parser = subparsers.add_parser("verify", help="independently re-check every knot of a plan file",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("plan", help="plan file (.json) written by climb plan")
    parser.add_argument("--scenario", metavar="FILE",
                        help="check against this scenario file (.toml) instead of the plan's embedded copy, and "
                             "list the differences between the two")
    parser.add_argument("--steps", type=_positive, metavar="N",
                        help="with --scenario: number of swings (overrides gait.swings, as climb plan --steps)")
    listing = parser.add_mutually_exclusive_group()
    listing.add_argument("--all", action="store_true", help="list every violation on its own line, not grouped")
    listing.add_argument("--json", action="store_true", help="print the whole report as JSON on stdout")
    parser.set_defaults(run=run, parser=parser)


def run(args):
    if args.steps is not None and args.scenario is None:
        args.parser.error("--steps needs --scenario FILE (it overrides the file's gait.swings)")
    plan = read_plan(args.plan)
    scenario = None if args.scenario is None else load_scenario(args.scenario, swings=args.steps)
    report = verify_plan(plan, scenario=scenario)
    if args.json:
        print(json.dumps({"file": str(args.plan), "scenario_file": args.scenario, **report.to_dict()}, indent=2))
    else:
        print(format_report(report, args.plan, every=args.all))
    return 0 if report.ok else EXIT_VIOLATIONS


def format_report(report, path, every=False):
    """The text report of ``report`` for the plan file ``path``: the violations grouped by condition and phase
    (`group_violations`), or ``every`` one on its own line; then what was timed and which scenario was used."""
    label = f"{path} ({report.name})"
    if report.ok or every:
        return report.format(label)
    groups = group_violations(report.violations)
    tail = dataclasses.replace(report, violations=[]).format(label).splitlines()[1:]   # timing and scenario lines
    header = (f"{label}: {len(report.violations)} violation(s) in {report.checks} checks at {report.knots} knots "
              f"(tolerance {TOL:g}), in {len(groups)} group(s) by condition and phase:")
    more = ([f"  (every violation on its own line: climb verify {path} --all; as JSON: --json)"]
            if len(groups) < len(report.violations) else [])
    return "\n".join([header, *(f"  {group_line(group)}" for group in groups), *more, *tail])


def group_violations(violations):
    """The violations in groups of one condition in one phase (the whole plan counts as one phase), in the order
    of their first violation."""
    groups = {}
    for violation in violations:
        groups.setdefault((violation.condition, violation.phase), []).append(violation)
    return list(groups.values())


def group_line(group):
    """One group in words: where (phase, knots), the condition, its worst amount and that violation's detail.

    A group of one is the violation's own line; otherwise the worst (largest amount; the first when no
    violation has an amount) stands for the group, with the count and the knot where it is."""
    if len(group) == 1:
        return group[0].line()
    measured = [v for v in group if v.amount is not None]
    worst = max(measured, key=lambda v: v.amount) if measured else group[0]
    first = group[0]
    where = "plan" if first.phase is None else f"phase {first.phase} ({first.phase_kind})"
    knots = sorted({v.knot for v in group if v.knot is not None})
    if knots:
        where += f", {_knot_ranges(knots)}"
    at = "" if worst.knot is None or len(knots) < 2 else f", at knot {worst.knot}"
    if measured:
        return f"{where}: {first.condition} by {worst.amount:.3g} (the worst of {len(group)}{at}): {worst.detail}"
    return f"{where}: {first.condition} ({len(group)} violations; the first{at}): {worst.detail}"


def _knot_ranges(knots):
    """Sorted knot indices in words: ``[0, 1, 2, 5]`` -> ``"knots 0-2, 5"``; one knot -> ``"knot 3"``."""
    if len(knots) == 1:
        return f"knot {knots[0]}"
    runs = [[knots[0], knots[0]]]
    for knot in knots[1:]:
        if knot == runs[-1][1] + 1:
            runs[-1][1] = knot
        else:
            runs.append([knot, knot])
    return "knots " + ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)
