"""Golden optimal costs (tests/golden_costs.json): re-solve every shipped scenario and compare.

Cost within rtol 1e-6 and the same status; the iteration count is recorded for
information. After an intended change of an optimum, regenerate the file with
``python -m planner.golden --update`` (planner/golden.py) and say why in the commit.
"""

import pytest

from planner.golden import load_golden, matches, record, scenario_paths
from tests.planning import FAST, INFEASIBLE

GOLDEN = load_golden()


def test_every_shipped_scenario_has_a_golden_entry():
    assert sorted(GOLDEN) == sorted(p.stem for p in scenario_paths())


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=() if p.stem in FAST + (INFEASIBLE,)
                                               else pytest.mark.slow) for p in scenario_paths()])
def test_optimal_cost_matches_the_golden_file(path):
    expected = GOLDEN[path.stem]
    actual = record(path)
    assert matches(expected, actual), f"{path.stem}: got {actual}, golden {expected}"
    if expected["status"] == "optimal":
        assert actual["cost"] == pytest.approx(expected["cost"], rel=1e-6)
