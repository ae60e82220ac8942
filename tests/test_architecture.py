"""The structure of the code, read from its imports (`bench.structure`): no import against the arrows of
docs/DESIGN.md ("Shape of the code"), no circle, viz reading plans only, models importing nothing of climb.

Each rule is checked on the real tree, and shown to fail on a tree that breaks it."""

import textwrap

import pytest

from bench.structure import ARROWS, against_the_arrows, circles, floors, import_graph, unit_of


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_no_import_goes_against_the_arrows(graph):
    assert against_the_arrows(graph) == []


def test_no_module_imports_itself_back_through_others(graph):
    assert circles(graph) == []


def test_every_module_belongs_to_a_unit_with_arrows(graph):
    assert [name for name in graph if unit_of(name) is None] == []


def test_viz_reads_plans_only(graph):
    reached = {target for name, edges in graph.items() if unit_of(name) == "viz" for _, target in edges}
    assert {unit_of(t) for t in reached if t.startswith("planner")} <= {"planner.base", "planner.plan"}
    assert not any(t.startswith("planner") for name, edges in graph.items() if unit_of(name) == "models"
                   for _, t in edges)


def test_planner_has_fewer_floors_than_before_the_split(graph):
    assert floors(graph) <= 10      # 14 before (33 flat modules beside 5 sub-packages)


def _tree(tmp_path, files):
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    for package in ("models", "planner", "viz"):
        (tmp_path / package).mkdir(exist_ok=True)
        for folder in [tmp_path / package, *(p for p in (tmp_path / package).rglob("*") if p.is_dir())]:
            (folder / "__init__.py").touch()
    return import_graph(tmp_path)


def test_a_forbidden_import_and_a_circle_are_found(tmp_path):
    graph = _tree(tmp_path, {
        "planner/plan/document.py": "from planner.nlp import solve\n",            # the plan's data reads the NLP
        "planner/nlp/solve.py": "from planner.plan.document import Plan\n",
        "viz/recording.py": "def f():\n    from planner.verify.knots import TOL\n",   # inside a function too
        "planner/verify/knots.py": "from . import stored\n",
        "planner/verify/stored.py": "from .knots import TOL\n",                   # relative imports resolved
        "models/sliding.py": "from planner.base.errors import ClimbError\n",
        "planner/base/errors.py": "",
    })
    assert sorted(against_the_arrows(graph)) == [
        ("models.sliding", 1, "planner.base.errors"), ("planner.plan.document", 1, "planner.nlp.solve"),
        ("viz.recording", 2, "planner.verify.knots")]
    assert sorted(circles(graph)) == [["planner.nlp.solve", "planner.plan.document"],
                                      ["planner.verify.knots", "planner.verify.stored"]]


def test_the_arrows_point_one_way():
    """No two units may import each other: the arrows of ARROWS form no circle either."""
    for unit, below in ARROWS.items():
        for other in below:
            other_unit = unit_of(other)
            assert not any(unit == u or unit.startswith(u + ".") for u in ARROWS.get(other_unit, ())), (unit, other)
