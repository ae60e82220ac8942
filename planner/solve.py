"""Solve a scenario: schedule -> initial guess -> transcription (cached) -> Ipopt -> `Solution`.

Ipopt runs with exact Hessians (CasADi's SX derivatives) and ``print_level 0``;
progress goes through an iteration hook (`IterationHook`, a CasADi Callback)
that hands every iterate to a listener as plain numpy arrays (`Iterate`): the
CLI's progress line and the live rerun stream both read it. Solvers are built
once per (structure, Ipopt options) and cached, so a re-solve of the same
problem shape only pays for Ipopt.
"""

import math
import time
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from models.stability import equilibrium_region

from .constraints.clearance import planes_under
from .cost import TERMS
from .errors import InfeasibleError
from .initial_guess import contacts_of, foothold_points, initial_guess, new_footholds
from .schedule import LIFTOFF, build_schedule
from .transcription import Structure, transcription_for


class PositionMap:
    """The exact affine map x -> (COM, base, pads) of one solve, as a sparse matrix in numpy.

    Evaluating it costs a few microseconds, against most of a millisecond for a CasADi call with
    its conversions: the live stream must not slow Ipopt down (bench/bench_viz.py).
    """

    def __init__(self, transcription, p):
        self._transcription, self._p = transcription, p

    @cached_property
    def _matrix(self):
        """``(rows, cols, values, offset)``, built on first use: a progress line alone never needs it."""
        size = self._transcription.x_layout.size
        jacobian, positions = self._transcription.positions_linearization(np.zeros(size), self._p)
        rows, cols = (np.array(index, dtype=np.intp) for index in jacobian.sparsity().get_triplet())
        return rows, cols, np.array(jacobian.nonzeros(), dtype=float), np.array(positions, dtype=float).ravel()

    @cached_property
    def _knots(self):
        return len(self._transcription.knots)

    def __call__(self, x):
        """``(com (knots, 2), base (knots, 2), pads (knots, legs, 2))`` at the decision vector ``x``."""
        rows, cols, values, offset = self._matrix
        flat = offset + np.bincount(rows, values * x[cols], minlength=len(offset))
        n = 2 * self._knots
        com = flat[:n].reshape(self._knots, 2)
        base = flat[n:2 * n].reshape(self._knots, 2)
        return com, base, flat[2 * n:].reshape(self._knots, -1, 2)


class Iterate:
    """One Ipopt iterate, as plain arrays (no CasADi types).

    iteration : int; objective : float
    infeasibility : float     # largest violation of a constraint or a bound
    x : np.ndarray            # the flat decision vector
    com, base : (knots, 2)    # [m], computed on first access (a progress line never pays for them)
    pads : (knots, legs, 2)   # [m]
    """

    def __init__(self, iteration, objective, infeasibility, x, position_map):
        self.iteration, self.objective, self.infeasibility, self.x = iteration, objective, infeasibility, x
        self._position_map = position_map

    @cached_property
    def _positions(self):
        return self._position_map(self.x)

    @property
    def com(self):
        return self._positions[0]

    @property
    def base(self):
        return self._positions[1]

    @property
    def pads(self):
        return self._positions[2]


class IterationHook(ca.Callback):
    """Ipopt's ``iteration_callback``: converts each iterate and passes it to ``listener``."""

    def __init__(self, transcription):
        ca.Callback.__init__(self)
        self._nx, self._ng = transcription.x_layout.size, len(transcription.lbg)
        self.listener = None
        self.bounds = None         # (lbx, ubx, lbg, ubg) of the running solve
        self.position_map = None   # `PositionMap` of the running solve
        self.count = 0
        self.construct("climb_iteration_hook", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self._nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self._ng)
        return ca.Sparsity(0, 0)

    def has_eval_buffer(self):
        return True

    def eval_buffer(self, arg, res):
        """Read the iterate from CasADi's buffers without copies through DM (tens of microseconds each)."""
        iteration = self.count
        self.count += 1
        np.frombuffer(res[0], dtype=float)[:] = 0.0
        if self.listener is None:
            return 0
        x = np.frombuffer(arg[0], dtype=float).copy()
        g = np.frombuffer(arg[2], dtype=float)
        lbx, ubx, lbg, ubg = self.bounds
        violation = max(0.0, float(np.max(lbg - g, initial=0.0)), float(np.max(g - ubg, initial=0.0)),
                        float(np.max(lbx - x, initial=0.0)), float(np.max(x - ubx, initial=0.0)))
        self.listener(Iterate(iteration, float(np.frombuffer(arg[1], dtype=float)[0]), violation, x,
                              self.position_map))
        return 0
        x, g = np.array(arg[0]).ravel(), np.array(arg[2]).ravel()
        lbx, ubx, lbg, ubg = self.bounds
        violation = max(0.0, float(np.max(lbg - g, initial=0.0)), float(np.max(g - ubg, initial=0.0)),
                        float(np.max(lbx - x, initial=0.0)), float(np.max(x - ubx, initial=0.0)))
        self.listener(Iterate(iteration, float(arg[1]), violation, x, self.position_map))
        return [0]


@dataclass
class Solution:
    """What Ipopt returned for one scenario, with everything needed to build a `Plan` or a diagnosis."""

    scenario: object
    transcription: object
    guess: object
    x: np.ndarray
    p: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    objective: float
    g: np.ndarray
    return_status: str
    success: bool
    iterations: int
    solve_time_s: float       # Ipopt alone
    build_time_s: float       # transcription and solver, 0 when both were cached
    ipopt_history: dict       # Ipopt's per-iteration record: obj, inf_pr, inf_du, mu, ... as lists

    @property
    def cost_terms(self):
        """``{name: {"weight", "value", "weighted"}}`` at the solution."""
        values = np.array(self.transcription.terms_function(self.x, self.p)).ravel()
        weights = self.transcription.p_layout.split(self.p)["weights"].ravel()
        return {name: {"weight": float(w), "value": float(v), "weighted": float(w * v)}
                for name, w, v in zip(TERMS, weights, values)}


_SOLVERS = {}


def _solver(transcription, options):
    key = (transcription.structure, options.max_iter, options.tol)
    if key not in _SOLVERS:
        hook = IterationHook(transcription)
        nlp = {"x": transcription.x_layout.vector(), "p": transcription.p_layout.vector(),
               "f": transcription.objective, "g": transcription.g}
        solver = ca.nlpsol("climb", "ipopt", nlp, {
            "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
            "ipopt.hessian_approximation": "exact", "ipopt.linear_solver": "mumps",
            "ipopt.max_iter": options.max_iter, "ipopt.tol": options.tol,
            "iteration_callback": hook, "error_on_fail": False})
        _SOLVERS[key] = (solver, hook)
    return _SOLVERS[key]


def structure_of(scenario, schedule, guess):
    """The `Structure` of ``scenario``: its schedule and the clearance planes chosen at the guess."""
    terrain = scenario.terrain_model
    pads = [guess.air[a] for a in range(schedule.air_count)]
    return Structure(schedule=schedule,
                     base_planes=tuple(planes_under(terrain, b) for b in guess.base),
                     pad_planes=tuple(planes_under(terrain, a) for a in pads))


def check_normals(scenario, schedule, points):
    """Refuse, in plain words, stances whose contact normals cannot hold the robot (SMT Prop. 5.1).

    Normals only depend on the segments, so this is decided before any solve.
    """
    for k, knot in enumerate(schedule.knots):
        if not (knot.kind == LIFTOFF or k == 0 or knot.touchdown):
            continue
        support = [knot.footholds[leg] for leg in knot.support]
        region = equilibrium_region(contacts_of(scenario, schedule, points, support))
        segments = [schedule.segments[f] for f in support]
        where = (f"swing {knot.swing} (leg {scenario.gait.leg(knot.swing)} lifts)" if knot.kind == LIFTOFF
                 else "the start stance" if k == 0 else f"the stance after swing {knot.swing}")
        if region.is_empty:
            raise InfeasibleError(
                f"{where}: the legs on segments {segments} have contact normals that do not positively span "
                f"the vertical, so no frictionless equilibrium exists there (Rimon et al. Prop. 5.1); "
                f"choose other gait.targets or terrain", phase=knot.phase, knot=knot.index,
                family="contact_normals", violation=math.inf)
        if knot.kind == LIFTOFF and region.kind != "line":
            raise InfeasibleError(
                f"{where}: the two legs that stay, on segments {segments}, have parallel normals; the two-leg "
                f"test of eq. 20 needs normal lines that meet (choose gait.targets so they lie on segments "
                f"of different slope)", phase=knot.phase, knot=knot.index, family="contact_normals",
                violation=math.inf)


def parameters(scenario, transcription):
    """The NLP parameter vector of ``scenario`` (terrain, robot, margins, box, weights)."""
    terrain = scenario.terrain_model
    robot, stability = scenario.robot, scenario.stability
    structure = transcription.structure
    segments = structure.schedule.segments
    box = np.array([[w.force[0], w.force[1], w.torque] for w in scenario.disturbance.vertices()]).T

    def planes(assignments):
        columns = [list(terrain.vertices[s]) + list(terrain.normal(s)) for group in assignments for s in group]
        return np.array(columns, dtype=float).T if columns else np.zeros((4, 1))

    return transcription.p_layout.join({
        "origin": np.array([terrain.vertices[s] for s in segments]).T,
        "direction": np.array([terrain.direction(s) for s in segments]).T,
        "normal": np.array([terrain.normal(s) for s in segments]).T,
        "mu": np.array([[terrain.mu(s) for s in segments]]),
        "start_s": [f.s for f in scenario.start],
        "masses": [robot.base_mass, robot.pad_mass],
        "pad_curvature": robot.pad_curvature,
        "box": box,
        "lambda_margin": stability.lambda_margin,
        "kappa_margin": stability.kappa_margin,
        "sliding_tolerance": stability.sliding_tolerance,
        "reach": robot.reach,
        "clearance": [robot.base_clearance, robot.pad_clearance],
        "base_planes": planes(structure.base_planes),
        "pad_planes": planes(structure.pad_planes),
        "weights": [getattr(scenario.cost, name) for name in TERMS],
    })


def bounds(scenario, transcription):
    """(lbx, ubx): footholds on their segments minus the margin; force margins and excesses >= 0."""
    terrain = scenario.terrain_model
    schedule = transcription.schedule
    layout = transcription.x_layout
    margin = scenario.robot.foothold_margin
    new = schedule.segments[schedule.start_count:]
    lower = {"foothold_s": [margin] * len(new), "forces3": 0.0, "forces2": 0.0, "sigma": 0.0}
    upper = {"foothold_s": [terrain.length(s) - margin for s in new]}
    return layout.join(lower, fill=-math.inf), layout.join(upper, fill=math.inf)


def guess_vector(transcription, guess):
    """The flat initial point of ``transcription`` from a `Guess`."""
    blocks = {"foothold_s": guess.foothold_s, "base": guess.base.T, "air": guess.air.T, "sigma": guess.sigma[None, :]}
    for name in ("forces3", "forces2"):
        columns = [(guess.forces[k] - guess.sigma[k]).ravel(order="F")
                   for k, (block, _) in sorted(transcription.force_column.items()) if block == name]
        if columns:
            blocks[name] = np.array(columns).T
    return transcription.x_layout.join(blocks)


def solve(scenario, listener=None):
    """Plan ``scenario`` with Ipopt and return the `Solution` (successful or not).

    Raises `InfeasibleError` before solving when the contact normals of a stance
    cannot hold the robot at all (`check_normals`).
    """
    schedule = build_schedule(scenario)
    check_normals(scenario, schedule, foothold_points(scenario, schedule, new_footholds(scenario, schedule)))
    guess = initial_guess(scenario, schedule)
    structure = structure_of(scenario, schedule, guess)
    started = time.perf_counter()
    transcription = transcription_for(structure)
    solver, hook = _solver(transcription, scenario.solver)
    build_time = time.perf_counter() - started
    p = parameters(scenario, transcription)
    lbx, ubx = bounds(scenario, transcription)
    x0 = np.clip(guess_vector(transcription, guess), lbx, ubx)
    hook.listener, hook.bounds, hook.count = listener, (lbx, ubx, transcription.lbg, transcription.ubg), 0
    hook.position_map = None if listener is None else PositionMap(transcription, p)
    started = time.perf_counter()
    try:
        result = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=transcription.lbg, ubg=transcription.ubg)
    finally:
        hook.listener = None
    solve_time = time.perf_counter() - started
    stats = solver.stats()
    return Solution(
        scenario=scenario, transcription=transcription, guess=guess,
        x=np.array(result["x"]).ravel(), p=p, lbx=lbx, ubx=ubx, objective=float(result["f"]),
        g=np.array(result["g"]).ravel(), return_status=stats["return_status"], success=bool(stats["success"]),
        iterations=int(stats["iter_count"]), solve_time_s=solve_time, build_time_s=build_time,
        ipopt_history={name: [float(v) for v in values] for name, values in stats.get("iterations", {}).items()
                       if isinstance(values, (list, tuple)) and all(isinstance(v, (int, float)) for v in values)})
