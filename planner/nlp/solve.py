"""Solve a scenario: schedule -> initial guess -> transcription (cached) -> Ipopt -> `Solution`.

Ipopt runs with exact Hessians (assembled from every body's SX derivatives,
`planner.nlp.assembly`), the adaptive barrier update and ``print_level 0``; progress goes through an iteration hook
(`IterationHook`, a CasADi Callback)
that hands every iterate to a listener as plain numpy arrays (`Iterate`): the
CLI's progress line and the live rerun stream both read it. Solvers are built
once per (structure, Ipopt options) and cached, so a re-solve of the same
problem shape only pays for Ipopt.
"""

import math
import time
from dataclasses import dataclass, replace
from functools import cached_property

import casadi as ca
import numpy as np

from models.stability import equilibrium_region

from models.motion_geometry import leg_sweeps, path_clearances

from planner.base import interrupts
from planner.base.errors import InfeasibleError
from planner.nlp.certificates import check_first_liftoff
from planner.nlp.constraints import goal
from planner.nlp.constraints.clearance import nearest_segments, peak_vertices, peaks_spanned, planes_beside, turns_of
from planner.nlp.constraints.legs import ABOVE, BASE, leg_rows
from planner.nlp.cost import TERMS
from planner.nlp.initial_guess import NOMINAL_HEIGHT, Guess, contacts_of, foothold_points, initial_guess, new_footholds
from planner.nlp.recent import Recent
from planner.nlp.strong_selection import SELECT, mode_margins, select_modes
from planner.nlp.transcription import CACHED_KNOTS, VERTICES, Structure, transcription_cache, transcription_for
from planner.plan.schedule import LIFTOFF, build_schedule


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


STALL = 10     # Ipopt iterates in a row at exactly the same point: the solve is stopped (`IterationHook`)
STALLED = "Iterate_Stalled"   # the return status of a solve so stopped


class IterationHook(ca.Callback):
    """Ipopt's ``iteration_callback``: converts each iterate and passes it to ``listener``, and stops Ipopt when an
    interrupt arrived (`planner.base.interrupts`: CasADi would swallow the KeyboardInterrupt and go on).

    It also stops a solve whose iterate has not moved for `STALL` iterations. Ipopt's restoration phase can
    get stuck in its "emergency mode" (no step at any regularisation, up to 1e20), where every iteration
    costs dozens of factorisations, 50 to 100 times a normal one, and the point never moves again (random
    corpus seed 73: 270 such iterations, 140 s of CPU). The test is exact equality of the iterate, so it is
    deterministic and never stops a solve that still moves.
    """

    def __init__(self, transcription):
        ca.Callback.__init__(self)
        self._nx, self._ng = transcription.x_layout.size, len(transcription.lbg)
        self.listener = None
        self.bounds = None         # (lbx, ubx, lbg, ubg) of the running solve
        self.position_map = None   # `PositionMap` of the running solve
        self.count = 0
        self.restart()
        self.construct("climb_iteration_hook", {})

    def restart(self):
        """Forget the iterates of an earlier solve (call before each solve)."""
        self._last, self._still, self.stalled = None, 0, False

    def note(self, x):
        """Count the iterates in a row at exactly ``x``; True (the solve is to stop) once `STALL` of them."""
        self._still = self._still + 1 if self._last is not None and np.array_equal(x, self._last) else 0
        self._last, self.stalled = x, self._still >= STALL
        return self.stalled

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
        """Read the iterate from CasADi's buffers without copies through DM (tens of microseconds each). The output
        ``ret`` is 1 to make Ipopt stop (a User_Requested_Stop) once an interrupt is noted or the iterate stalled,
        0 otherwise."""
        iteration = self.count
        self.count += 1
        stop = np.frombuffer(res[0], dtype=float)
        x = np.frombuffer(arg[0], dtype=float).copy()
        stop[:] = float(self.note(x))          # non-zero: Ipopt stops (the iterate stalled)
        if self.listener is not None and not interrupts.requested():
            try:
                g = np.frombuffer(arg[2], dtype=float)
                lbx, ubx, lbg, ubg = self.bounds
                violation = max(0.0, float(np.max(lbg - g, initial=0.0)), float(np.max(g - ubg, initial=0.0)),
                                float(np.max(lbx - x, initial=0.0)), float(np.max(x - ubx, initial=0.0)))
                self.listener(Iterate(iteration, float(np.frombuffer(arg[1], dtype=float)[0]), violation, x,
                                      self.position_map))
            except KeyboardInterrupt as interrupt:     # raised by the listener: kept for `_solve_structure`
                if not interrupts.note(interrupt):
                    raise
        if interrupts.requested():
            stop[:] = 1.0
        return 0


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
    selection_rounds: int = 1  # solves run: the first plus re-selections of planes, leg pairs and modes (`solve`)

    @property
    def cost_terms(self):
        """``{name: {"weight", "value", "weighted"}}`` at the solution."""
        values = np.array(self.transcription.terms_function(self.x, self.p)).ravel()
        weights = self.transcription.p_layout.split(self.p)["weights"].ravel()
        return {name: {"weight": float(w), "value": float(v), "weighted": float(w * v)}
                for name, w, v in zip(TERMS, weights, values)}


_SOLVERS = Recent(CACHED_KNOTS, lambda key: len(key[0].schedule.knots))   # key: (structure, options)


def _solver(transcription, options, mu_strategy):
    key = (transcription.structure, options.max_iter, options.tol, mu_strategy)
    return _SOLVERS.get_or_build(key, lambda: _build_solver(transcription, options, mu_strategy))


def _build_solver(transcription, options, mu_strategy):
    hook = IterationHook(transcription)
    nlp, grad_f, jac_g, hess_lag = transcription.nlp_functions
    solver = ca.nlpsol("climb", "ipopt", nlp, {
        # derivatives assembled from the bodies of the constraint families (`planner.nlp.assembly`)
        "grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag,
        "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
        "ipopt.hessian_approximation": "exact", "ipopt.linear_solver": "mumps",
        # the adaptive barrier update by default (measured when introduced: 33 instead of 90 iterations on
        # the default scenario, 90 instead of 198 on 16 swings, with the checks between knots)
        "ipopt.mu_strategy": mu_strategy,
        # MUMPS with AMD ordering: 12 instead of 17 ms per iteration on 16 swings, same optima
        "ipopt.mumps_pivot_order": 0,
        "ipopt.max_iter": options.max_iter, "ipopt.tol": options.tol,
        "iteration_callback": hook, "error_on_fail": False})
    return solver, hook


def structure_of(scenario, schedule, base, air, points, strong_threshold=SELECT):
    """The `Structure` of ``scenario``: its schedule, and the clearance planes, peak discs and leg-terrain pairs
    chosen at the configuration ``base`` (knots, 2), ``air`` (air knots, 2), ``points`` (footholds, 2).

    Along its path (the base over every interval, the swinging pad from its old foothold through the air
    knots to its new one), a point keeps above the planes of its neighbour too when no peak lies between
    them, and passes every peak between them at its clearance (`constraints.clearance`).
    """
    terrain = scenario.terrain_model
    turns = turns_of(terrain)
    knots = range(len(schedule.knots))
    swinging = [schedule.swinging_leg(k) for k in knots[:-1]]
    pad_ends = [(_pad_at(schedule, air, points, k, leg), _pad_at(schedule, air, points, k + 1, leg))
                for k, leg in enumerate(swinging) if leg is not None]
    # the nearest segment of every point the rows are chosen for, in one evaluation: bases, air pads, pad paths
    nearest = iter(nearest_segments(terrain, np.vstack([base, air, *pad_ends] if pad_ends else [base, air])
                                    .reshape(-1, 2)).tolist())
    base_near = [next(nearest) for _ in knots]
    air_near = [next(nearest) for _ in range(len(air))]
    pad_near = iter([(next(nearest), next(nearest)) for _ in pad_ends])
    base_planes = {k: set(planes_beside(turns, base_near[k])) for k in knots}
    pad_planes = {k: set(planes_beside(turns, air_near[knot.air])) for k, knot in enumerate(schedule.knots)
                  if knot.air is not None}
    base_discs, pad_discs = set(), set()
    for k, leg in enumerate(swinging):
        _path_rows(turns, base_near[k], base_near[k + 1], base_planes, k, base_discs)
        if leg is not None:
            _path_rows(turns, *next(pad_near), pad_planes, k, pad_discs)
    base_planes = [tuple(sorted(base_planes[k])) for k in sorted(base_planes)]
    pad_planes = [tuple(sorted(pad_planes[k])) for k in sorted(pad_planes)]
    sides, ends, middles = leg_vertices(terrain, schedule, base, air, points)
    base_discs, pad_discs = tuple(sorted(base_discs)), tuple(sorted(pad_discs))
    return Structure(schedule=schedule, base_planes=tuple(base_planes), pad_planes=tuple(pad_planes),
                     base_discs=base_discs, pad_discs=pad_discs, leg_sides=sides, leg_ends=ends,
                     leg_middles=middles,
                     strong_modes=_strong_modes(scenario, schedule, base, air, points, strong_threshold),
                     point_mass=scenario.robot.point_mass)


def _strong_modes(scenario, schedule, base, air, points, threshold):
    """The strong-equilibrium rows a configuration selects (none in weak plans)."""
    if scenario.stability.equilibrium != "strong":
        return ()
    pads = [_pads(schedule, air, points, k) for k in range(len(schedule.knots))]
    return select_modes(mode_margins(scenario, schedule, base, pads, points), threshold)


def _path_rows(turns, start, end, planes, k, discs):
    """Rows of the straight motion from a point nearest to segment ``start`` (knot k) to one nearest to ``end``
    (knot k + 1): shared planes or peak discs. ``turns``: `constraints.clearance.turns_of`.

    ``planes`` maps knot -> set of plane segments (only knots with plane rows: footholds have none).
    """
    peaks = peaks_spanned(turns, start, end)
    if peaks:
        discs.update((k, v) for v in peaks)
        return
    shared = set(planes_beside(turns, start)) | set(planes_beside(turns, end))
    for j in (k, k + 1):
        if j in planes:
            planes[j].update(shared)


def _merge(*groups):
    return tuple(sorted(set().union(*groups)))


def _merge_sided(old, new):
    """Leg entries ``old`` plus those of ``new`` for (knot, leg, vertex) keys not in ``old``: a pair keeps the side
    it was selected with (the solution it is re-selected at satisfies it; a second side would pin the pad)."""
    kept = {entry[:3] for entry in old}
    return _merge(old, [entry for entry in new if entry[:3] not in kept])


def _pad_at(schedule, air, points, k, leg):
    """Position of ``leg``'s pad at knot ``k`` (an air knot or a foothold)."""
    knot = schedule.knots[k]
    return air[knot.air] if knot.footholds[leg] is None else points[knot.footholds[leg]]


def _pads(schedule, air, points, k):
    return [_pad_at(schedule, air, points, k, leg) for leg in range(len(schedule.knots[k].footholds))]


def leg_vertices(terrain, schedule, base, air, points):
    """``(sides, ends, middles)`` of `constraints.legs` at a configuration, for peaks within a leg's span.

    A peak within the span of a leg at either end of an interval is kept below that leg at both ends and
    between them, in the form `_interval_form` chooses. ``sides`` are (knot, leg, reference, sign); ``ends``
    and ``middles`` (knot, leg, vertex, sign), sign 0 for the product form and ABOVE for the height rows.
    Where two intervals would give one knot's (leg, peak) row both signs, the interval whose reference is the
    base takes the product form (both signs would pin the leg onto the peak).
    """
    vertices = peak_vertices(terrain)
    count = len(schedule.knots)
    if not vertices or count < 2:
        return (), (), ()
    pads = np.array([_pads(schedule, air, points, k) for k in range(count)], dtype=float)       # (knots, legs, 2)
    base = np.asarray(base, dtype=float)
    peaks = np.array([terrain.vertices[v] for v in vertices])
    low, high = np.minimum(base[:, None, 0], pads[:, :, 0]), np.maximum(base[:, None, 0], pads[:, :, 0])
    inside = (low[:, :, None] < peaks[:, 0]) & (peaks[:, 0] < high[:, :, None])                # (knots, legs, peaks)
    within = inside[:-1] | inside[1:]                                                           # (intervals, ...)
    forms = {(int(k), int(leg), vertices[v]): _interval_form(base[k:k + 2], pads[k:k + 2, leg], peaks[v], vertices[v])
             for k, leg, v in zip(*np.nonzero(within))}
    signs = {}
    for (k, leg, vertex), (reference, sign) in forms.items():
        if reference is not None:
            for j in (k, k + 1):
                signs.setdefault((j, leg, vertex), set()).add(sign)
    for (k, leg, vertex), (reference, sign) in forms.items():
        if reference == BASE and any(len(signs[(j, leg, vertex)]) > 1 for j in (k, k + 1)):
            forms[(k, leg, vertex)] = (None, 0)
    sides, ends, middles = set(), set(), set()
    for (k, leg, vertex), (reference, sign) in forms.items():
        middles.add((k, leg, vertex, sign))
        for j in (k, k + 1):
            if sign != ABOVE:
                ends.add((j, leg, vertex, sign))
            if reference is not None:
                sides.add((j, leg, reference, sign))
    return tuple(sorted(sides)), tuple(sorted(ends)), tuple(sorted(middles))


def _interval_form(base, pad, peak, vertex):
    """``(reference, sign)`` of the leg rows of one interval (`constraints.legs`), from the base and pad at its two
    knots (2 x 2 each) and the peak (2,), vertex index ``vertex``.

    The pad's side of the base (reference BASE) when it does not pass under the base, unless it passes over the
    peak's x; then both ends of the leg above the peak's height (None, ABOVE) when they are, else the side of the
    base still if it holds. The pad's side of the peak when it passes under the base but not over the peak; else
    (None, 0), the product form.
    """
    of_base = np.sign(pad[:, 0] - base[:, 0]).astype(int)
    of_peak = np.sign(pad[:, 0] - peak[0]).astype(int)
    base_kept, peak_kept = of_base[0] == of_base[1] != 0, of_peak[0] == of_peak[1] != 0
    above = min(pad[:, 1].min(), base[:, 1].min()) >= peak[1]
    if base_kept and peak_kept:
        return BASE, int(of_base[0])
    if not peak_kept and above:
        return None, ABOVE
    if base_kept:
        return BASE, int(of_base[0])
    if peak_kept:
        return vertex, int(of_peak[0])
    return None, 0


def _leg_vertex_parameters(terrain, structure):
    """``(leg_vertex 3 x n, leg_reference 3 x m)``: the peak and sign of every peak row, ends then middles
    (`constraints.legs.leg_rows`), and of every side row the reference vertex's x (0 for the base), 1 where the
    reference is the base (0 else) and the sign."""
    entries = leg_rows(structure)
    vertex = (np.array([[*terrain.vertices[v], side] for _, _, v, side in entries]).T if entries
              else np.zeros((3, 1)))
    reference = (np.array([[0.0, 1.0, side] if r == BASE else [terrain.vertices[r][0], 0.0, side]
                           for _, _, r, side in structure.leg_sides]).T if structure.leg_sides else np.zeros((3, 1)))
    return vertex, reference


def _disc_parameters(terrain, discs, clearances):
    """(4 x n): the peak vertex and the required clearance at both ends of every disc row."""
    if not discs:
        return np.zeros((4, 1))
    return np.array([[*terrain.vertices[v], *clearances(k)] for k, v in discs]).T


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
    budget = scenario.inertial_budget
    leg_vertex, leg_reference = _leg_vertex_parameters(terrain, structure)

    def planes(assignments):
        columns = [list(terrain.vertices[s]) + list(terrain.normal(s)) for group in assignments for s in group]
        return np.array(columns, dtype=float).T if columns else np.zeros((4, 1))

    return transcription.p_layout.join({
        "origin": np.array([terrain.vertices[s] for s in segments]).T,
        "direction": np.array([terrain.direction(s) for s in segments]).T,
        "length": np.array([[terrain.length(s) for s in segments]]),
        "normal": np.array([terrain.normal(s) for s in segments]).T,
        "mu": np.array([[terrain.mu(s) for s in segments]]),
        "start_s": [f.s for f in scenario.start],
        "masses": [robot.base_mass, robot.pad_mass],
        "base_inertia": robot.base_inertia,
        "pad_curvature": robot.pad_curvature,
        "box": box,
        "sliding_wrenches": np.array([[p, q] for p in budget.p for q in budget.q]).T,
        "lambda_margin": stability.lambda_margin,
        "kappa_margin": stability.kappa_margin,
        "strong_margin": stability.strong_margin,
        "sliding_tolerance": stability.sliding_tolerance,
        "reach": robot.reach,
        "clearance": [robot.base_clearance, robot.pad_clearance],
        "base_planes": planes(structure.base_planes),
        "pad_planes": planes(structure.pad_planes),
        "base_discs": _disc_parameters(terrain, structure.base_discs, lambda k: [robot.base_clearance] * 2),
        "pad_discs": _disc_parameters(terrain, structure.pad_discs,
                                      lambda k: structure.schedule.pad_clearances(k, robot.pad_clearance)),
        "leg_vertex": leg_vertex,
        "leg_reference": leg_reference,
        "weights": [getattr(scenario.cost, name) for name in TERMS],
    })


def bounds(scenario, transcription):
    """(lbx, ubx): footholds on their segments minus the margin (and beyond the goal, `constraints.goal`); force
    margins and excesses >= 0."""
    terrain = scenario.terrain_model
    schedule = transcription.schedule
    layout = transcription.x_layout
    margin = scenario.robot.foothold_margin
    new = schedule.segments[schedule.start_count:]
    lower = {"foothold_s": goal.lower_bounds(scenario, schedule, [margin] * len(new)), "forces3": 0.0,
             "forces2": 0.0, "forces_td": 0.0, "sigma": 0.0}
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
    columns = [(guess.touchdown_forces[k] - guess.sigma[k]).ravel(order="F")
               for k in sorted(transcription.touchdown_column)]
    if columns:
        blocks["forces_td"] = np.array(columns).T
    return transcription.x_layout.join(blocks)


def solution_guess(solution):
    """The `Guess` at the decision vector of ``solution``: the inverse of `guess_vector`, so that a later solve
    can start where this one ended (``solve(..., start=...)``)."""
    transcription = solution.transcription
    blocks = transcription.x_layout.split(solution.x)
    sigma = blocks["sigma"].ravel()
    forces = [blocks[block][:, column].reshape(-1, VERTICES, order="F") + sigma[k]
              for k, (block, column) in sorted(transcription.force_column.items())]
    touchdown = {k: blocks["forces_td"][:, j].reshape(-1, VERTICES, order="F") + sigma[k]
                 for k, j in transcription.touchdown_column.items()}
    base, air = blocks["base"].T, blocks["air"].T
    schedule = transcription.schedule
    points = foothold_points(solution.scenario, schedule, blocks["foothold_s"].ravel())
    robot = solution.scenario.robot
    pads = np.array([_pads(schedule, air, points, k) for k in range(len(schedule.knots))])
    com = (robot.base_mass * base + robot.pad_mass * pads.sum(axis=1)) / robot.total_mass
    return Guess(foothold_s=blocks["foothold_s"].ravel(), base=base, air=air, com=com, forces=tuple(forces),
                 touchdown_forces=touchdown, sigma=sigma)


def report_stage(listener, text):
    """Tell ``listener`` what runs before Ipopt's first iterate, if it listens to stages (a ``stage(text)``
    method, as the CLI's progress line has): a long plan spends seconds in selection and the build. Each stage
    starts with `planner.base.interrupts.check`: an interrupt CasADi swallowed in the stage before ends the run here."""
    interrupts.check()
    stage = getattr(listener, "stage", None)
    if stage is not None:
        stage(text)


SELECTION_ROUNDS = 4   # solves at most: the first, then re-selections of planes and leg pairs at the solution
UNSAFE = 1e-6          # [m] an interval whose exact clearance or leg check fails by more is re-selected


def solve(scenario, listener=None, guess_height=NOMINAL_HEIGHT, mu_strategy=None, foothold_fraction=0.5, start=None):
    """Plan ``scenario`` with Ipopt and return the `Solution` (successful or not); the guess puts the COM
    ``guess_height`` above the mean foothold and the new footholds ``foothold_fraction`` along their segments
    (`planner.nlp.initial_guess`). ``start`` replaces the guess: a `Solution` of a problem on the same schedule (the
    weak problem of a strong scenario, `planner.strategy.attempts`, or the same problem: a restart from its
    iterate), from whose decision vector Ipopt starts (the decision variables do not depend on the rows), the
    rows chosen at its configuration; or a `Guess` on the schedule of ``scenario`` (a warm start spliced from a
    neighbouring candidate's solution, `planner.strategy.warm`), from which the rows are chosen as from the
    default guess. ``guess_height`` and ``foothold_fraction`` are then unused.

    The clearance planes, leg-terrain pairs and strong-equilibrium modes are chosen at the initial guess
    (`structure_of`). When the exact checks of the motion between knots (`models.motion_geometry`, what `climb
    verify` runs) fail on some intervals of the solution, the rows of those intervals are selected again
    at the solution, and so are the contact modes excluded there by less than the strong margin
    (`planner.nlp.strong_selection`); rows are added, never removed, and Ipopt starts again from that solution, up
    to SELECTION_ROUNDS solves. Either happens only where the solution fails a condition: a mode without a row
    that the solution excludes by the strong margin is an inactive constraint there.
    Raises `InfeasibleError` before solving when the contact normals of a stance cannot hold the robot at
    all (`check_normals`).
    """
    schedule = build_schedule(scenario)
    points = foothold_points(scenario, schedule, new_footholds(scenario, schedule))
    check_normals(scenario, schedule, points)
    check_first_liftoff(scenario, schedule, points)
    mu_strategy = scenario.solver.mu_strategy if mu_strategy is None else mu_strategy
    if start is None or isinstance(start, Guess):
        guess = initial_guess(scenario, schedule, guess_height, foothold_fraction) if start is None else start
        configuration, x0 = (guess.base, guess.air, foothold_points(scenario, schedule, guess.foothold_s)), None
    else:
        guess, configuration, x0 = start.guess, _configuration(start), start.x
    report_stage(listener, f"choosing the clearance planes, leg pairs and contact modes of {len(schedule.knots)} knots")
    structure = structure_of(scenario, schedule, *configuration)
    totals, history = {"iterations": 0, "solve": 0.0, "build": 0.0}, {}
    for round_ in range(SELECTION_ROUNDS):
        solution = _solve_structure(scenario, structure, guess, x0, listener, mu_strategy,
                                    iterates=len(history.get("obj", ())))
        totals["iterations"] += solution.iterations
        totals["solve"] += solution.solve_time_s
        totals["build"] += solution.build_time_s
        for name, values in solution.ipopt_history.items():
            history.setdefault(name, []).extend(values)
        if not solution.success:
            break
        configuration = _configuration(solution)
        report_stage(listener, "checking the motion between the knots")
        unsafe = unsafe_intervals(scenario, schedule, *configuration)
        refined = _refine(scenario, schedule, structure, configuration, unsafe)
        if refined == structure:
            break
        structure, x0 = refined, solution.x
    solution.iterations, solution.solve_time_s, solution.build_time_s = (
        totals["iterations"], totals["solve"], totals["build"])
    solution.ipopt_history, solution.selection_rounds = history, round_ + 1
    return solution


def unsafe_intervals(scenario, schedule, base, air, points):
    """Indices k of the intervals (knot k to k + 1) whose motion fails an exact check by more than UNSAFE:
    base or swinging-pad clearance along the straight motion, or a leg through the terrain (all intervals
    at once, `models.motion_geometry.path_clearances` and `leg_sweeps`)."""
    terrain, robot = scenario.terrain_model, scenario.robot
    paths, legs = [], []          # (interval, motion)
    for k in range(len(schedule.knots) - 1):
        paths.append((k, (base[k], base[k + 1], robot.base_clearance, robot.base_clearance)))
        first, second = _pads(schedule, air, points, k), _pads(schedule, air, points, k + 1)
        leg = schedule.swinging_leg(k)
        if leg is not None:
            paths.append((k, (first[leg], second[leg], *schedule.pad_clearances(k, robot.pad_clearance))))
        legs += [(k, (base[k], base[k + 1], first[leg], second[leg])) for leg in range(len(first))]
    unsafe = {k for (k, _), c in zip(paths, path_clearances(terrain, [m for _, m in paths])) if c.slack < -UNSAFE}
    unsafe |= {k for (k, _), sweep in zip(legs, leg_sweeps(terrain, [m for _, m in legs]))
               if sweep.crosses and sweep.depth > UNSAFE}
    return unsafe


def _refine(scenario, schedule, structure, configuration, unsafe):
    """``structure`` plus the rows that a selection at ``configuration`` gives to the ``unsafe`` intervals, and the
    contact modes excluded there by less than the strong margin."""
    modes = _merge(structure.strong_modes, _strong_modes(scenario, schedule, *configuration,
                                                         scenario.stability.strong_margin))
    if not unsafe:
        return replace(structure, strong_modes=modes)
    fresh = structure_of(scenario, schedule, *configuration)
    knots = {j for k in unsafe for j in (k, k + 1)}
    air = [k for k, knot in enumerate(schedule.knots) if knot.air is not None]
    base_planes = [_merge(old, new) if k in knots else old
                   for k, (old, new) in enumerate(zip(structure.base_planes, fresh.base_planes))]
    pad_planes = [_merge(old, new) if k in knots else old
                  for k, old, new in zip(air, structure.pad_planes, fresh.pad_planes)]
    return Structure(
        schedule=schedule, base_planes=tuple(base_planes), pad_planes=tuple(pad_planes),
        base_discs=_merge(structure.base_discs, [d for d in fresh.base_discs if d[0] in unsafe]),
        pad_discs=_merge(structure.pad_discs, [d for d in fresh.pad_discs if d[0] in unsafe]),
        leg_sides=_merge_sided(structure.leg_sides, [e for e in fresh.leg_sides if e[0] in knots]),
        leg_ends=_merge_sided(structure.leg_ends, [e for e in fresh.leg_ends if e[0] in knots]),
        leg_middles=_merge_sided(structure.leg_middles, [e for e in fresh.leg_middles if e[0] in unsafe]),
        strong_modes=modes, point_mass=structure.point_mass)


def _configuration(solution):
    """(base, air, foothold points) of a solution: where `structure_of` re-selects."""
    blocks = solution.transcription.x_layout.split(solution.x)
    schedule = solution.transcription.schedule
    points = foothold_points(solution.scenario, schedule, blocks["foothold_s"].ravel())
    return blocks["base"].T, blocks["air"].T, points


def _solve_structure(scenario, structure, guess, start, listener, mu_strategy, iterates):
    """One Ipopt solve of ``structure``, from ``guess`` or from the decision vector ``start``; the hook numbers
    its iterates on from ``iterates`` (those of earlier rounds)."""
    started = time.perf_counter()
    if structure not in transcription_cache():
        report_stage(listener, f"building the NLP of {len(structure.schedule.knots)} knots")
    transcription = transcription_for(structure)
    solver, hook = _solver(transcription, scenario.solver, mu_strategy)
    build_time = time.perf_counter() - started
    p = parameters(scenario, transcription)
    lbx, ubx = bounds(scenario, transcription)
    x0 = np.clip(guess_vector(transcription, guess) if start is None else start, lbx, ubx)
    hook.listener, hook.bounds = listener, (lbx, ubx, transcription.lbg, transcription.ubg)
    hook.count = iterates
    hook.restart()
    hook.position_map = None if listener is None else PositionMap(transcription, p)
    started = time.perf_counter()
    try:
        with interrupts.held():    # Ctrl-C or SIGTERM stops Ipopt at its next iterate and is raised here
            result = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=transcription.lbg, ubg=transcription.ubg)
    finally:
        hook.listener = None
    solve_time = time.perf_counter() - started
    stats = solver.stats()
    return Solution(
        scenario=scenario, transcription=transcription, guess=guess,
        x=np.array(result["x"]).ravel(), p=p, lbx=lbx, ubx=ubx, objective=float(result["f"]),
        g=np.array(result["g"]).ravel(), return_status=STALLED if hook.stalled else stats["return_status"],
        success=bool(stats["success"]),
        iterations=int(stats["iter_count"]), solve_time_s=solve_time, build_time_s=build_time,
        ipopt_history={name: [float(v) for v in values] for name, values in stats.get("iterations", {}).items()
                       if isinstance(values, (list, tuple)) and all(isinstance(v, (int, float)) for v in values)})
