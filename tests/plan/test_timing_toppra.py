"""An independent cross-check of the minimum interval durations (`planner.plan.timing.durations`) with toppra.

toppra (TOPP-RA, Pham & Pham 2018) computes the *time-optimal* parameterisation of a geometric path under
constraints that are linear in the path acceleration. Here, per moving knot interval of the default plan
(zigzag_30):

* the path lives in the configuration space of the point masses (`durations.masses_of`: the base, then
  one pad per leg), the stacked positions ``q = (base, pad_0, ..., pad_{legs-1})`` in R^{2 (legs + 1)}; it is
  the straight line from the interval's start to its end, a ``toppra.SplineInterpolator`` through three
  collinear waypoints at s = 0, 1/2, 1 (the cubic spline of collinear, evenly spaced points is the line);
* the box is written from the physics alone, without `models.inertial`: the effective (d'Alembert) wrench
  of the point masses at the COM, ``f_x = M (p_e g - a_c,x)``, ``f_y = -M (g + a_c,y)``,
  ``tau = M (q_e g - h)``, ``h = sum (m_j / M) (r_j - c) x a_j`` with c and the arms taken at the *current*
  position q(s) (`effective_wrenches`), is the "inverse dynamics" of a
  ``toppra.constraint.SecondOrderConstraint``, and the box ``p = f_x / |f_y|`` in [p_lo, p_hi],
  ``q = tau / |f_y|`` in [q_lo, q_hi], ``f_y <= 0``, multiplied out by ``|f_y| = -f_y``, is its polyhedron
  ``F w <= 0`` (`box_polyhedron`), one block per vertex of the external box;
* toppra (``toppra.algorithm.TOPPRA``, Seidel LP solver, ``ParametrizeConstAccel`` output) returns the
  time-optimal rest-to-rest motion: bang-bang, u_max up to the switch, u_min after it.

Along a straight line with one common parameter, ``a_j = Delta_j s''`` exactly (toppra's velocity-squared
term ``b(s)`` is zero, checked), and h does not depend on s: with ``r_j = r_j0 + s Delta_j`` and
``c = c_0 + s Delta_c``, the s-part of ``sum m_j (r_j - c) x Delta_j`` is
``s (sum m_j Delta_j x Delta_j - Delta_c x sum m_j Delta_j) = s (0 - M Delta_c x Delta_c) = 0``; toppra's
coefficients ``a(s), c(s)``, evaluated at every gridpoint from q(s), are checked constant. So the allowed
path accelerations form one interval ``[-d, a]`` along the whole line (`models.inertial.acceleration_interval`),
and the rest-to-rest optimum over s in [0, 1] is the closed form

    v_peak^2 = 2 a d / (a + d),   T_bb = v_peak / a + v_peak / d = sqrt(2 (a + d) / (a d)).

Our minimum-jerk quintic with peak |s''| = P / T^2 (P = PEAK_ACCELERATION = 10 / sqrt(3)) needs
``T_q = sqrt(P / min(a, d))``, so, when the inertial budget sets the duration,

    T_q / T_bb = sqrt(P max(a, d) / (2 (a + d)))   in [sqrt(P) / 2, sqrt(P / 2)) = [1.2014, 1.6993),

sqrt(P) / 2 = 1.2014 for a symmetric interval (a = d). The quintic is slower by design (it is smooth: its
acceleration is continuous and vanishes at the knots; the bang-bang jumps from +a to -d).

Measured on zigzag_30 timed stop-and-go by its box alone (21 moving intervals, all limited by the inertial
budget; toppra on 201 gridpoints): T_q / T_toppra min 1.2023, median 1.2058, max 1.3290, equal to T_q / T_bb and
to the expected ratio above; T_toppra / T_bb - 1 between 3e-7 and 3.2e-6 (toppra's only error is its switching
segment). The q sides give a and d far apart when the COM's vertical displacement is not small against eta
(for q in [-w, w]: a = w g / (eta - w Dc_y), d = w g / (eta + w Dc_y)).

The fly-through profile (`planner.plan.timing.optimal`) is checked the same way on its own path: toppra along each
rest-to-rest run's blended path (`BlendedPath`, the run's straight pieces and corner blends with their exact
derivatives: here the velocity-squared term is not zero on the blends) under the same box. Measured: ours /
toppra's min 1.0102, median 1.0117, max 1.0271 over 5 runs (ours keeps 2 % of the box at its grid points).

`bench/bench_timing.py` reports the same ratios and toppra's time.
"""

import dataclasses
import math
import statistics
from dataclasses import dataclass
from itertools import product

import numpy as np
import pytest
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.constraint import DiscretizationType

from models.inertial import acceleration_interval, homogeneous_coordinates
from planner.inputs.scenario import TimingOptions
from planner.plan.motion import intervals
from planner.plan.timing import time_plan
from planner.plan.timing.blends import choose_blends
from planner.plan.timing.durations import displacement, masses_of, moves
from planner.plan.timing.path import runs
from planner.plan.timing.profile import PEAK_ACCELERATION

GRIDPOINTS = 201          # toppra's discretisation of s in [0, 1]
TOPPRA_VS_CLOSED_FORM = 1e-3    # toppra's time may exceed the closed form by this (its switching
                                # segment; measured 3.2e-6 on 201 gridpoints)
FEASIBLE = 1e-6           # slack of the box for toppra's own trajectory, in half-widths (LP round-off)
SCENARIO = "zigzag_30"


# --- the physics, written here from Newton-Euler (no code of models.inertial) ------------------------------

def effective_wrenches(masses, q, qdd, gravity, externals):
    """The effective wrench (f_x, f_y, tau) [N, N, N m] at the COM for every external vertex, stacked.

    q, qdd : (2 n,) stacked positions [m] and accelerations [m/s^2] of the n point masses.
    """
    r, a = np.reshape(q, (-1, 2)), np.reshape(qdd, (-1, 2))
    total = masses.sum()
    com, a_com = masses @ r / total, masses @ a / total
    arms = r - com
    h = float(masses @ (arms[:, 0] * a[:, 1] - arms[:, 1] * a[:, 0])) / total
    rows = []
    for p_e, q_e in externals:
        rows += [total * (p_e * gravity - a_com[0]), -total * (gravity + a_com[1]), total * (q_e * gravity - h)]
    return np.array(rows)


def box_polyhedron(box_p, box_q, vertices):
    """(F, g) with ``F w <= g`` exactly when every block (f_x, f_y, tau) of w has f_y <= 0 and
    f_x / |f_y| in box_p, tau / |f_y| in box_q (times |f_y| = -f_y)."""
    (p_lo, p_hi), (q_lo, q_hi) = box_p, box_q
    block = np.array([[1.0, p_hi, 0.0],        # f_x <= p_hi |f_y|
                      [-1.0, -p_lo, 0.0],      # f_x >= p_lo |f_y|
                      [0.0, q_hi, 1.0],        # tau <= q_hi |f_y|
                      [0.0, -q_lo, -1.0],      # tau >= q_lo |f_y|
                      [0.0, 1.0, 0.0]])        # f_y <= 0: the contacts push
    F = np.kron(np.eye(vertices), block)
    return F, np.zeros(F.shape[0])


def box_coordinates(masses, q, qdd, gravity, external=(0.0, 0.0)):
    """(p, q) of the effective wrench: f_x / |f_y|, tau / |f_y|."""
    f_x, f_y, tau = effective_wrenches(masses, q, qdd, gravity, [external])
    return f_x / -f_y, tau / -f_y


# --- toppra -----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Comparison:
    """One moving interval: the time-optimal durations and ours."""

    index: int
    quintic: float        # [s] plan.timing's duration (minimum-jerk quintic)
    limited_by: str
    toppra: float         # [s] toppra's time-optimal rest-to-rest duration
    closed_form: float    # [s] T_bb from models.inertial.acceleration_interval
    upper: float          # [1/s^2] u_max = a
    lower: float          # [1/s^2] u_min = -d
    trajectory: object    # toppra's time-parameterised trajectory (ParametrizeConstAccel)
    path_accelerations: np.ndarray   # [1/s^2] toppra's s'' on each of its grid segments
    path: object          # the straight geometric path (toppra.SplineInterpolator)

    @property
    def expected_ratio(self):
        """T_q / T_bb when the inertial budget sets T_q: sqrt(P max(a, d) / (2 (a + d)))."""
        a, d = self.upper, -self.lower
        return math.sqrt(PEAK_ACCELERATION * max(a, d) / (2.0 * (a + d)))


def externals_of(scenario):
    """The distinct vertices (p_e, q_e) of the scenario's external box."""
    return sorted(set(product(scenario.external.p, scenario.external.q)))


def straight_path(interval):
    """The straight line of the stacked mass positions over ``interval`` as a toppra path on s in [0, 1]."""
    start, delta = displacement(interval)
    q0, dq = start.ravel(), delta.ravel()
    return toppra.SplineInterpolator([0.0, 0.5, 1.0], np.array([q0, q0 + 0.5 * dq, q0 + dq]))


def box_constraint(scenario, discretization=DiscretizationType.Interpolation):
    """The box of ``scenario.disturbance`` as a toppra SecondOrderConstraint on the stacked mass positions."""
    masses, gravity, externals = masses_of(scenario.robot), scenario.gravity, externals_of(scenario)
    F, g = box_polyhedron(scenario.disturbance.p, scenario.disturbance.q, len(externals))
    return toppra.constraint.SecondOrderConstraint(
        lambda q, qd, qdd: effective_wrenches(masses, q, qdd, gravity, externals),
        lambda q: F, lambda q: g, dof=2 * len(masses), discretization_scheme=discretization)


def time_optimal(path, constraint, gridpoints=GRIDPOINTS):
    """(trajectory, s'' per grid segment) of toppra's time-optimal rest-to-rest motion along ``path``
    ((None, None) when it fails)."""
    grid = np.linspace(0.0, 1.0, gridpoints)
    algorithm = toppra.algorithm.TOPPRA([constraint], path, gridpoints=grid,
                                        solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
    trajectory = algorithm.compute_trajectory(sd_start=0.0, sd_end=0.0)
    if trajectory is None:
        return None, None
    squared = algorithm.problem_data.sd_vec ** 2           # x = s'^2 at the gridpoints: x' = 2 s''
    return trajectory, np.diff(squared) / (2.0 * np.diff(grid))


def closed_form_interval(interval, scenario):
    """models.inertial.acceleration_interval of ``interval`` (the interval the planner's durations use)."""
    masses = masses_of(scenario.robot)
    start, delta = displacement(interval)
    total = masses.sum()
    arms = start - masses @ start / total
    eta = float(masses @ (arms[:, 0] * delta[:, 1] - arms[:, 1] * delta[:, 0])) / total
    return acceleration_interval(masses @ delta / total, eta, scenario.disturbance.p, scenario.disturbance.q,
                                 externals_of(scenario), scenario.gravity)


def bang_bang_duration(upper, lower):
    """The rest-to-rest time over s in [0, 1] at s'' = upper, then s'' = lower: sqrt(2 (a + d) / (a d))."""
    a, d = upper, -lower
    return math.sqrt(2.0 * (a + d) / (a * d))


def compare(plan, scenario, gridpoints=GRIDPOINTS):
    """`Comparison` of every moving interval of ``plan`` (timed with plan.timing)."""
    out = []
    constraint = box_constraint(scenario)
    for index, (interval, timed) in enumerate(zip(intervals(plan), plan.timing["intervals"])):
        if not moves(interval):
            continue
        path = straight_path(interval)
        trajectory, path_accelerations = time_optimal(path, constraint, gridpoints)
        assert trajectory is not None, f"interval {index}: toppra found no parameterisation"
        allowed = closed_form_interval(interval, scenario)
        out.append(Comparison(index, timed["duration"], timed["limited_by"], float(trajectory.duration),
                              bang_bang_duration(allowed.upper, allowed.lower), allowed.upper, allowed.lower,
                              trajectory, path_accelerations, path))
    return out


def summary(values):
    """(min, median, max)."""
    return min(values), statistics.median(values), max(values)


# --- tests ------------------------------------------------------------------------------------------------

def box_only(scenario, profile):
    """``scenario`` timed by its box alone (no external part, no limits) with the given profile."""
    return dataclasses.replace(scenario, external=dataclasses.replace(scenario.external, p=(0.0, 0.0), q=(0.0, 0.0)),
                               timing=TimingOptions(profile=profile, rate=scenario.timing.rate))


@pytest.fixture(scope="module")
def solved_default():
    from tests.planning import solved
    solution, plan = solved(SCENARIO)
    return solution.scenario, plan


@pytest.fixture(scope="module")
def timed(solved_default):
    """The default plan timed stop-and-go by the box alone: every duration is the quintic's under the box."""
    scenario, plan = solved_default
    free = box_only(scenario, "stop-and-go")
    timing, trajectory = time_plan(plan, free)
    return free, dataclasses.replace(plan, timing=timing, trajectory=trajectory)


@pytest.fixture(scope="module")
def comparisons(timed):
    scenario, plan = timed
    return compare(plan, scenario)


def test_the_default_plan_moves_and_is_limited_by_the_inertial_budget(timed, comparisons):
    scenario, plan = timed
    assert externals_of(scenario) == [(0.0, 0.0)], "the default plan has no external part"
    assert len(comparisons) >= 10
    assert all(c.limited_by.startswith("inertial budget") for c in comparisons)


def test_straight_line_constraint_does_not_depend_on_the_path_position(timed, comparisons):
    """toppra's canonical coefficients from the physics at q(s): a(s) and c(s) constant, b(s) = 0."""
    scenario, _ = timed
    gridpoints = np.linspace(0.0, 1.0, 11)
    constraint = box_constraint(scenario, DiscretizationType.Collocation)
    for c in comparisons:
        a_s, b_s, c_s, *_ = constraint.compute_constraint_params(c.path, gridpoints)
        scale = np.abs(c_s).max()
        assert np.allclose(c.path(gridpoints, 2), 0.0, atol=1e-12), "the path is not straight"
        assert np.abs(b_s).max() <= 1e-12 * scale
        assert np.abs(a_s - a_s[0]).max() <= 1e-9 * np.abs(a_s).max(), f"interval {c.index}: h depends on s"
        assert np.abs(c_s - c_s[0]).max() <= 1e-12 * scale


def test_toppra_interval_is_the_closed_form_interval(timed, comparisons):
    """The acceleration interval of toppra's constraint (F (a u + c) <= g) is acceleration_interval's."""
    scenario, _ = timed
    constraint = box_constraint(scenario, DiscretizationType.Collocation)
    for c in comparisons:
        a_s, _, c_s, F, g, *_ = constraint.compute_constraint_params(c.path, np.array([0.0, 1.0]))
        slope, bound = F[0] @ a_s[0], g[0] - F[0] @ c_s[0]
        upper = min(bound[slope > 0] / slope[slope > 0])
        lower = max(bound[slope < 0] / slope[slope < 0])
        assert upper == pytest.approx(c.upper, rel=1e-9), c.index
        assert lower == pytest.approx(c.lower, rel=1e-9), c.index


def test_toppra_reproduces_the_bang_bang_closed_form(comparisons):
    ratios = [c.toppra / c.closed_form for c in comparisons]
    lo, median, hi = summary(ratios)
    print(f"\nT_toppra / T_bb over {len(ratios)} intervals: min {lo:.7f}, median {median:.7f}, max {hi:.7f}")
    for c, ratio in zip(comparisons, ratios):
        # the discrete optimum is a feasible continuous motion, so never faster than the continuous one
        assert 1.0 - 1e-9 <= ratio <= 1.0 + TOPPRA_VS_CLOSED_FORM, (c.index, ratio)


def test_toppra_is_bang_bang(comparisons):
    """toppra's path accelerations are u_max before the switch and u_min after it (one switching segment)."""
    for c in comparisons:
        us = c.path_accelerations
        at_upper, at_lower = np.isclose(us, c.upper, rtol=1e-6), np.isclose(us, c.lower, rtol=1e-6)
        switch = int(np.flatnonzero(~at_upper)[0])
        assert at_upper[:switch].all() and at_lower[switch + 1:].all(), c.index
        assert c.lower <= us[switch] <= c.upper, c.index


def test_our_durations_are_never_faster_than_time_optimal(comparisons):
    ratios = [c.quintic / c.toppra for c in comparisons]
    closed = [c.quintic / c.closed_form for c in comparisons]
    print(f"\nT_quintic / T_toppra: min {min(ratios):.4f}, median {statistics.median(ratios):.4f}, "
          f"max {max(ratios):.4f}; T_quintic / T_bb: min {min(closed):.4f}, median {statistics.median(closed):.4f}, "
          f"max {max(closed):.4f}; sqrt(P) / 2 = {math.sqrt(PEAK_ACCELERATION) / 2:.4f}")
    for c in comparisons:
        assert c.quintic >= c.toppra, c.index
        assert c.quintic >= c.closed_form, c.index


def test_quintic_over_time_optimal_is_the_expected_ratio(comparisons):
    """T_q / T_bb = sqrt(P max(a, d) / (2 (a + d))) exactly; toppra's within its discretisation."""
    for c in comparisons:
        expected = c.expected_ratio
        assert math.sqrt(PEAK_ACCELERATION) / 2 - 1e-12 <= expected < math.sqrt(PEAK_ACCELERATION / 2)
        assert c.quintic / c.closed_form == pytest.approx(expected, rel=1e-9), c.index
        assert c.quintic / c.toppra == pytest.approx(expected, rel=TOPPRA_VS_CLOSED_FORM), c.index


def _box_excess(scenario, masses, positions, accelerations):
    """The largest excess of (p, q) beyond a side of the box over the samples, in half-widths of the box's
    side (<= 0: inside; 1: as far outside as the box is wide from its middle)."""
    (p_lo, p_hi), (q_lo, q_hi) = scenario.disturbance.p, scenario.disturbance.q
    half_p, half_q = (p_hi - p_lo) / 2, (q_hi - q_lo) / 2
    worst = -math.inf
    for q, qdd in zip(positions, accelerations):
        p, tq = box_coordinates(masses, q, qdd, scenario.gravity)
        worst = max(worst, (p - p_hi) / half_p, (p_lo - p) / half_p, (tq - q_hi) / half_q, (q_lo - tq) / half_q)
    return worst


def test_toppra_trajectory_holds_and_a_faster_one_does_not(timed, comparisons):
    """toppra's trajectory keeps (p, q) in the box; time-scaled by 0.5 (s'' times 4) it leaves the box at
    its peak acceleration, and already time-scaled by 0.98 (s'' times 1.04) it does."""
    scenario, _ = timed
    masses = masses_of(scenario.robot)
    for c in comparisons:
        times = np.linspace(0.0, c.toppra, 301)
        positions, accelerations = c.trajectory(times), c.trajectory(times, 2)
        # our physics is models.inertial's (a consistency check of the two, not used by toppra)
        p, q = homogeneous_coordinates(masses, positions.reshape(len(times), -1, 2),
                                       accelerations.reshape(len(times), -1, 2), scenario.gravity)
        mine = np.array([box_coordinates(masses, x, xdd, scenario.gravity) for x, xdd in zip(positions, accelerations)])
        assert np.allclose(mine, np.column_stack([p, q]), rtol=1e-12, atol=1e-14)
        assert _box_excess(scenario, masses, positions, accelerations) <= FEASIBLE, c.index
        peak = int(np.argmax(np.abs(accelerations).max(axis=1)))
        half = _box_excess(scenario, masses, positions[peak:peak + 1], 4.0 * accelerations[peak:peak + 1])
        assert half >= 1.0, (c.index, half)     # far outside: 4x the acceleration that touches a side
        assert _box_excess(scenario, masses, positions, accelerations / 0.98 ** 2) > 0, c.index


# --- the fly-through profile: toppra along the same blended path ------------------------------------------

class BlendedPath(toppra.interpolator.AbstractGeometricPath):
    """A `planner.plan.timing.path.Run` (straight pieces and quadratic corner blends) as toppra's geometric path of the
    stacked mass positions, s in [0, run.length]; the derivatives are the run's own closed forms."""

    def __init__(self, run):
        self.run = run

    def __call__(self, path_positions, order=0):
        scalar = np.isscalar(path_positions)
        values = self.run.evaluate(np.atleast_1d(path_positions))[order]
        flat = values.reshape(len(values), -1)
        return flat[0] if scalar else flat

    @property
    def dof(self):
        return self.run.knots[0].size

    @property
    def path_interval(self):
        return np.array([0.0, float(self.run.length)])

    @property
    def waypoints(self):
        return None


FLY_GRIDPOINTS = 120      # toppra's gridpoints per knot interval of a run (the blends' ends included)
FLY_THROUGH_RATIO = (0.995, 1.03)   # ours / toppra's: ours keeps GRID_MARGIN = 2 % of the box at its grid points


@pytest.fixture(scope="module")
def fly_through(solved_default):
    """(our duration, toppra's duration) of every run of the default plan timed fly-through by the box alone."""
    scenario, plan = solved_default
    free = box_only(scenario, "fly-through")
    timing, _ = time_plan(plan, free)
    constraint = box_constraint(free)
    out = []
    for run in choose_blends(runs(intervals(plan)), free):
        ours = sum(timing["intervals"][k]["duration"] for k in run.starts)
        grid = np.unique(np.concatenate([np.linspace(0.0, run.length, FLY_GRIDPOINTS * run.length + 1),
                                         run.breakpoints()]))
        algorithm = toppra.algorithm.TOPPRA([constraint], BlendedPath(run), gridpoints=grid,
                                            solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
        trajectory = algorithm.compute_trajectory(sd_start=0.0, sd_end=0.0)
        assert trajectory is not None, f"run from plan knot {run.starts[0]}: toppra found no parameterisation"
        out.append((run, ours, float(trajectory.duration)))
    return out


def test_fly_through_runs_are_toppra_time_optimal_on_the_blended_path(fly_through):
    """Each rest-to-rest run of the fly-through timing (blended corners, not stopping at its inner knots) takes
    toppra's time-optimal duration on the same path under the same box, within our 2 % grid margin."""
    ratios = [ours / theirs for _, ours, theirs in fly_through]
    print(f"\nfly-through / toppra over {len(ratios)} runs: min {min(ratios):.4f}, "
          f"median {statistics.median(ratios):.4f}, max {max(ratios):.4f}")
    assert any(len(run.intervals) > 1 and run.blends[1:-1].any() for run, _, _ in fly_through)
    for (run, ours, theirs), ratio in zip(fly_through, ratios):
        assert FLY_THROUGH_RATIO[0] <= ratio <= FLY_THROUGH_RATIO[1], (run.starts.tolist(), ours, theirs)
