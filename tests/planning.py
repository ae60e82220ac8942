"""Shared problem factory for the planner tests: shipped scenarios, solved once per test session."""

import functools
from pathlib import Path

from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
FEASIBLE = ("zigzag_30", "rough_slope", "stairs", "ledge", "long_zigzag")
FAST = ("zigzag_30", "rough_slope", "stairs")     # the rest are marked slow where they are used
INFEASIBLE = "icy_infeasible"


def scenario_path(name):
    return SCENARIOS / f"{name}.toml"


@functools.lru_cache(maxsize=None)
def solved(name):
    """(Solution, Plan) of a shipped scenario, solved once."""
    solution = solve(load_scenario(scenario_path(name)))
    return solution, plan_from_solution(solution)


def played_faster(data, factor):
    """A copy of plan-file JSON ``data`` whose every time (samples, intervals, phases, total) is times ``factor``:
    the same path played 1 / ``factor`` times as fast, each point reached ``factor`` times as late (path speeds
    divided by ``factor``, path accelerations by its square; the stored inertial values are then the old ones)."""
    import json

    from tests.sample_columns import sample_columns, set_sample_columns

    fast = json.loads(json.dumps(data))
    columns = sample_columns(fast)
    columns["t"] *= factor
    columns["s_dot"] /= factor
    columns["s_ddot"] /= factor ** 2
    set_sample_columns(fast, columns)
    for interval in fast["timing"]["intervals"]:
        interval["duration"] *= factor
    for phase in fast["timing"]["phases"]:
        phase["duration"] *= factor
    fast["timing"]["total"] *= factor
    return fast


def assert_drawn_robust_region(polygon, knot, disturbance, bounds, grid=(24, 12), band=1e-3):
    """A drawn robust polygon (closed or not, (n, 2) [m]) is the robust region of ``knot``'s stance inside
    ``bounds`` (xmin, xmax, ymin, ymax), checked point by point on a grid against the equilibrium LP at
    the four vertices of the plan's ``disturbance`` box ({"p", "q"}); points within ``band`` [m] of the
    drawn outline are skipped. Needs no region code of `models` or `viz`: only the LP of eq. (1).
    """
    import math

    import numpy as np
    from matplotlib.path import Path as MplPath

    from models import Contact, WrenchBox
    from models.equilibrium import equilibrium_multipliers

    contacts = [Contact(c.point, c.normal, c.mu, math.inf if c.pad_curvature is None else c.pad_curvature)
                for c in knot.contacts]
    wrenches = WrenchBox(tuple(disturbance["p"]), tuple(disturbance["q"])).vertices()
    outline = MplPath(np.asarray(polygon, dtype=float))
    xmin, xmax, ymin, ymax = bounds
    inside = 0
    for x in np.linspace(xmin, xmax, grid[0] + 2)[1:-1]:
        for y in np.linspace(ymin, ymax, grid[1] + 2)[1:-1]:
            wide, narrow = (outline.contains_point((x, y), radius=r) for r in (band, -band))
            if wide != narrow:
                continue                     # on the outline, within band (orientation decides the sign)
            robust = all(equilibrium_multipliers(contacts, (x, y), w) is not None for w in wrenches)
            assert robust == wide, f"({x:.4f}, {y:.4f}): drawn {'inside' if wide else 'outside'}, LP says {robust}"
            inside += robust
    assert inside > 0, "no grid point inside the drawn robust region"


def guess_transcription(name):
    """(scenario, Transcription, guess vector) of a shipped scenario, freshly built at its initial guess."""
    from planner.nlp.initial_guess import foothold_points, initial_guess
    from planner.plan.schedule import build_schedule
    from planner.nlp.solve import guess_vector, structure_of
    from planner.nlp.transcription import Transcription

    scenario = load_scenario(scenario_path(name))
    schedule = build_schedule(scenario)
    guess = initial_guess(scenario, schedule, 0.6, 0.5)
    structure = structure_of(scenario, schedule, guess.base, guess.air,
                             foothold_points(scenario, schedule, guess.foothold_s))
    transcription = Transcription(structure)
    return scenario, transcription, guess_vector(transcription, guess)
