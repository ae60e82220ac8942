"""climb verify's text report groups the violations by condition and phase (count, knots, the worst amount and
its detail); --all lists every violation and --json carries the full list."""

import json
from collections import defaultdict

import pytest

from planner import cli
from planner.commands.verify import _knot_ranges, group_line
from planner.verify.knots import Violation
from tests.planning import solved


@pytest.fixture(scope="module")
def tampered(tmp_path_factory):
    """zigzag_30's plan with the base of every knot of phases 0 and 1 moved 0.5 m right: dozens of violations."""
    path = tmp_path_factory.mktemp("verify") / "tampered.json"
    solved("zigzag_30")[1].write(path)
    data = json.loads(path.read_text())
    for phase in data["phases"][:2]:
        for knot in phase["knots"]:
            knot["base"][0] += 0.5
    path.write_text(json.dumps(data))
    return path


def _run(capsys, *argv):
    code = cli.main(["verify", *map(str, argv)])
    return code, capsys.readouterr().out


def test_violations_are_grouped_by_condition_and_phase_with_the_worst_of_each(tampered, capsys):
    code, text = _run(capsys, tampered, "--json")
    report = json.loads(text)
    violations = report["violations"]
    groups = defaultdict(list)
    for v in violations:
        groups[(v["condition"], v["phase"])].append(v)
    assert code == 1 and len(violations) > 2 * len(groups) > 4       # grouping has something to do
    code, text = _run(capsys, tampered)
    lines = text.splitlines()
    assert code == 1
    assert lines[0] == (f"{tampered} (zigzag_30): {len(violations)} violation(s) in {report['checks']} checks at "
                        f"{report['knots']} knots (tolerance 1e-06), in {len(groups)} group(s) by condition and phase:")
    listed = lines[1:1 + len(groups)]
    assert lines[1 + len(groups)] == (f"  (every violation on its own line: climb verify {tampered} --all; "
                                      f"as JSON: --json)")
    for (condition, phase), members in groups.items():
        where = "plan" if phase is None else f"phase {phase} ({members[0]['phase_kind']})"
        measured = [v for v in members if v["amount"] is not None]
        if not measured:            # e.g. a time law that does not hold: the first stands for the group
            [line] = [line for line in listed if line.startswith(f"  {where}") and f": {condition}" in line]
            assert line.endswith(members[0]["detail"])
            assert len(members) == 1 or f"({len(members)} violations; the first" in line
            continue
        worst = max(measured, key=lambda v: v["amount"])
        [line] = [line for line in listed if line.startswith(f"  {where}") and f": {condition} by " in line]
        assert f" by {worst['amount']:.3g}" in line and line.endswith(worst["detail"])
        if len(members) > 1:
            assert f"(the worst of {len(members)}" in line


def test_all_lists_every_violation_on_its_own_line(tampered, capsys):
    _, text = _run(capsys, tampered, "--json")
    violations = json.loads(text)["violations"]
    code, text = _run(capsys, tampered, "--all")
    assert code == 1
    assert sum(line.startswith(("  phase ", "  plan: ")) for line in text.splitlines()) == len(violations)
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["verify", str(tampered), "--all", "--json"])
    assert exit_info.value.code == 2


def test_a_group_without_amounts_shows_its_first_violation():
    group = [Violation(0, "stance", k, "robust_equilibrium", None, f"vertex {k}") for k in (0, 1, 2, 3)]
    assert group_line(group) == ("phase 0 (stance), knots 0-3: robust_equilibrium (4 violations; the first, at knot 0): "
                                 "vertex 0")
    assert group_line(group[:1]) == group[0].line() == "phase 0 (stance), knot 0: robust_equilibrium: vertex 0"
    at_one_knot = [Violation(2, "stance", 0, "touchdown_equilibrium", amount, f"vertex {i}")
                   for i, amount in enumerate((1, 3, 2))]
    assert group_line(at_one_knot) == "phase 2 (stance), knot 0: touchdown_equilibrium by 3 (the worst of 3): vertex 1"


@pytest.mark.parametrize("knots, text", [([3], "knot 3"), ([0, 1, 2, 5], "knots 0-2, 5"), ([1, 3], "knots 1, 3"),
                                         ([0, 1, 4, 5, 6, 9], "knots 0-1, 4-6, 9")])
def test_knot_ranges(knots, text):
    assert _knot_ranges(knots) == text
