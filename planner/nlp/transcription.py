"""The 3-2-3 gait as one NLP: decision variables, parameters, constraint families, cost (DESIGN.md).

`Transcription(structure)` builds, once per `Structure`, the bodies of every
constraint family (`planner/nlp/constraints/`), cost term (`planner.nlp.cost`) and
reported quantity: one SX expression of one call, built from the `models` twins
on a `KnotView` of local symbols, and the index of each of its inputs in every
call (`planner.nlp.assembly`). The NLP's functions and derivatives are assembled from
them, so the symbolic work does not grow with the plan. Everything numeric
(terrain geometry, masses, margins, disturbance box, cost weights) is an NLP
parameter, so a new scenario with the same structure re-uses the transcription
and the Ipopt solver built from it (`transcription_for` and `planner.nlp.solve` cache
both by structure, the most recent within `CACHED_KNOTS`).

Decision variables
    foothold_s      arc parameter of every new foothold along its segment [m]
    base            base position at every knot [m]
    air             swinging-pad position at every swing knot after liftoff [m]
    sigma           force margin of every knot (>= 0, bound)
    forces3/forces2 excess of every cone-edge multiplier over its knot's sigma (>= 0,
                    bound), per box vertex per loaded contact, at three- and
                    two-legged knots: multiplier = sigma + excess
    forces_td       the same for the two legs that carried the swing, at every
                    touchdown instant (`constraints.touchdown`)
Forces are weight-relative (M g = 1) so that every unknown is O(1) for Ipopt.
Writing the multipliers as ``sigma + excess`` makes the margin ``multiplier >=
sigma >= 0`` a pair of simple bounds instead of one inequality row per
multiplier, which keeps Ipopt's linear systems small.
"""

from collections import defaultdict
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from planner.nlp.assembly import Assembly, Body, Template
from planner.nlp.constraints import FAMILIES
from planner.nlp.cost import TERMS, cost_bodies
from planner.nlp.layout import Layout
from planner.nlp.recent import Recent
from planner.plan.body import squared_radius_of_gyration

VERTICES = 4   # corners of the disturbance box (Or & Rimon Thm. 2)
PAD = 5        # v-entries of a pad: arc parameter, segment origin (2), direction (2)
CONTACT = 9    # v-entries of a loaded contact: PAD's, normal (2), mu, segment length


@dataclass(frozen=True)
class Structure:
    """What the NLP's shape depends on; equal structures share one built solver."""

    schedule: object          # planner.plan.schedule.Schedule
    base_planes: tuple        # per knot: terrain segments whose half-planes the base stays above
    pad_planes: tuple         # per air knot: the same for the swinging pad
    base_discs: tuple = ()    # (knot, terrain vertex): a peak the base passes between knot and knot + 1
    pad_discs: tuple = ()     # (knot, terrain vertex): the same for the swinging pad
    leg_sides: tuple = ()     # (knot, leg, reference, sign): the pad on one side of the base (reference
                              # constraints.legs.BASE) or of a terrain vertex at that knot
    leg_ends: tuple = ()      # (knot, leg, terrain vertex, sign): a peak kept below the leg at that knot
                              # (sign 0: the product form, `constraints.legs`)
    leg_middles: tuple = ()   # the same between knot and knot + 1 (Bernstein middle rows)
    strong_modes: tuple = ()  # (knot, instant, box vertex, mode): strong-equilibrium rows
                              # (`planner.nlp.strong_selection`)
    point_mass: bool = False  # the locked body has no inertia (`planner.inputs.scenario.Robot.point_mass`): the strong
                              # rows take the point mass's conditions (`models.contact_modes`)


class Indices:
    """Where every quantity of the NLP sits in the value vector ``v = [x; p; 0]``, per knot and foothold."""

    def __init__(self, transcription):
        self._x, self._p = transcription.x_layout, transcription.p_layout
        self.nx, self.np = self._x.size, self._p.size
        self.zero = self.nx + self.np
        schedule = transcription.schedule
        start = schedule.start_count
        footholds = len(schedule.segments)
        s = [self.p("start_s")[f, 0] if f < start else self.x("foothold_s")[f - start, 0] for f in range(footholds)]
        origin, direction, normal = self.p("origin"), self.p("direction"), self.p("normal")
        self.pad_of_foothold = np.array([[s[f], *origin[:, f], *direction[:, f]] for f in range(footholds)])
        self.contact = np.array([[*self.pad_of_foothold[f], *normal[:, f], self.p("mu")[0, f], self.p("length")[0, f]]
                                 for f in range(footholds)])
        air = self.x("air")
        base, sigma = self.x("base"), self.x("sigma")
        knots = transcription.knots
        self.base = base.T                                           # (knots, 2)
        self.sigma = sigma[0]                                        # (knots,)
        self.pads = np.array([[self.pad_of_foothold[f] if f is not None else [self.zero, *air[:, k.air], self.zero,
                                                                               self.zero]
                               for f in k.footholds] for k in knots])  # (knots, legs, PAD)
        # one index matrix per block, and copies of its columns: a view would keep the whole matrix alive for
        # every knot (quadratic in the plan's length: 400 MB at 256 swings)
        blocks = {name: self.x(name) for name in ("forces3", "forces2", "forces_td")}
        self.forces = {i: blocks[block][:, column].copy() for i, (block, column) in transcription.force_column.items()}
        self.touchdown_forces = {k: blocks["forces_td"][:, j].copy() for k, j in transcription.touchdown_column.items()}

    def x(self, name):
        """v-indices of the decision block ``name`` as its (rows, cols) matrix."""
        return self._x.indices(name)

    def p(self, name):
        """v-indices of the parameter block ``name`` as its (rows, cols) matrix."""
        return self.nx + self._p.indices(name)


def pad_points(columns):
    """Positions (2 x n) of pads from their PAD entries (PAD x n): segment origin + s direction
    (a pad in the air gathers its position as the origin and zeros for s and the direction)."""
    return columns[1:3, :] + ca.repmat(columns[0, :], 2, 1) * columns[3:5, :]


class SupportView:
    """Loaded contacts of a call: points, normals, mu (2 x k, 1 x k), arc parameters and segment lengths."""

    def __init__(self, fields, forces=None):
        k = fields.shape[0] // CONTACT
        columns = ca.reshape(fields, CONTACT, k)
        self.s = [columns[0, j] for j in range(k)]
        self.length = [columns[8, j] for j in range(k)]
        self.points = pad_points(columns[:PAD, :])
        self.normals = columns[5:7, :]
        self.mu = columns[7, :]
        self.forces = forces


class KnotView:
    """One knot of every call of a body, as local symbols of its `Template` (created when first used).

    ``knots``: the knot of each call. The attributes are those the constraint families read:
    base, pads (2 x legs), com, rho2, points/normals/mu/support_s/support_length of the loaded
    contacts, forces (2 k x VERTICES multipliers), sigma, and ``carried`` (a `SupportView`) at
    touchdown knots.
    """

    def __init__(self, problem, template, knots, prefix=""):
        self._problem, self.template, self._prefix = problem, template, prefix
        self.knots = np.asarray(knots, dtype=np.int64)
        self._index = problem.indices

    def _field(self, name, index):
        return self.template.field(self._prefix + name, index)

    def param(self, name):
        return self.template.param(self._index, name)

    @cached_property
    def base(self):
        return self._field("base", self._index.base[self.knots].T)

    @cached_property
    def pads(self):
        legs = self._index.pads.shape[1]
        fields = self._field("pads", self._index.pads[self.knots].reshape(len(self.knots), legs * PAD).T)
        columns = ca.reshape(fields, PAD, legs)
        return pad_points(columns)

    def pad(self, legs):
        """The position (2 x 1) of leg ``legs[c]``'s pad in every call c."""
        fields = self._field("pad", self._index.pads[self.knots, np.asarray(legs, dtype=np.int64)].T)
        return pad_points(fields)

    @cached_property
    def com(self):
        masses = self.param("masses")
        legs = self.pads.shape[1]
        return (masses[0] * self.base + masses[1] * ca.sum2(self.pads)) / (masses[0] + legs * masses[1])

    @cached_property
    def rho2(self):
        masses = self.param("masses")
        return squared_radius_of_gyration(self.com, self.base, [self.pads[:, leg] for leg in range(self.pads.shape[1])],
                                          masses[0], masses[1], self.param("base_inertia"))

    def contacts(self, footholds, name="support"):
        """A `SupportView` of the contacts on ``footholds[c]`` (equally many in every call c)."""
        index = self._index.contact[np.array(footholds, dtype=np.int64)].reshape(len(self.knots), -1).T
        return SupportView(self._field(name, index))

    @cached_property
    def _support(self):
        return self.contacts([self._problem.loaded_footholds(k) for k in self.knots])

    @property
    def points(self):
        return self._support.points

    @property
    def normals(self):
        return self._support.normals

    @property
    def mu(self):
        return self._support.mu

    @property
    def support_s(self):
        return self._support.s

    @property
    def support_length(self):
        return self._support.length

    @cached_property
    def sigma(self):
        return self._field("sigma", self._index.sigma[self.knots][None, :])

    @cached_property
    def forces(self):
        index = np.array([self._index.forces[k] for k in self.knots]).T
        return ca.reshape(self._field("forces", index), index.shape[0] // VERTICES, VERTICES) + self.sigma

    @cached_property
    def carried(self):
        """The legs that carried the swing, at a touchdown knot's touchdown instant."""
        support = self.contacts([self._problem.carried_footholds(k) for k in self.knots], "carried")
        index = np.array([self._index.touchdown_forces[k] for k in self.knots]).T
        support.forces = ca.reshape(self._field("carried_forces", index), 4, VERTICES) + self.sigma
        return support


class Transcription:
    """The NLP of one `Structure`: variables, parameters, constraint rows, cost terms, report functions."""

    def __init__(self, structure):
        self.structure = structure
        self.schedule = schedule = structure.schedule
        self.knots = schedule.knots
        self.vertices = VERTICES
        x, p = Layout(), Layout()
        self.x_layout, self.p_layout = x, p
        footholds = len(schedule.segments)
        new = footholds - schedule.start_count
        knot_count = len(self.knots)
        three = [i for i, k in enumerate(self.knots) if len(k.support) == 3]
        two = [i for i, k in enumerate(self.knots) if len(k.support) == 2]
        touchdowns = [i for i, k in enumerate(self.knots) if k.touchdown]

        # parameters: the numbers of a scenario (planner.nlp.solve.parameters fills them)
        for name, rows, cols in (
                ("origin", 2, footholds),        # first vertex of each foothold's segment [m]
                ("direction", 2, footholds),     # unit direction of that segment
                ("length", 1, footholds),        # its length [m]
                ("normal", 2, footholds),        # its unit normal, into the body
                ("mu", 1, footholds),            # its friction coefficient
                ("start_s", schedule.start_count, 1),
                ("masses", 2, 1),                # base, one pad [kg]
                ("base_inertia", 1, 1),          # [kg m^2]
                ("pad_curvature", 1, 1),         # kappa_B [1/m], inf for a point pad
                ("box", 3, VERTICES),            # (p, -1, q) of each box vertex
                ("sliding_wrenches", 2, VERTICES),   # (p, q) of each corner of the inertial budget
                ("lambda_margin", 1, 1),
                ("kappa_margin", 1, 1),
                ("strong_margin", 1, 1),
                ("sliding_tolerance", 1, 1),
                ("reach", 2, 1),
                ("clearance", 2, 1),             # base, swinging pad [m]
                ("base_planes", 4, max(1, sum(map(len, structure.base_planes)))),
                ("pad_planes", 4, max(1, sum(map(len, structure.pad_planes)))),
                ("base_discs", 4, max(1, len(structure.base_discs))),   # vertex, c0, c1
                ("pad_discs", 4, max(1, len(structure.pad_discs))),
                ("leg_vertex", 3, max(1, len(structure.leg_ends) + len(structure.leg_middles))),   # peak, sign
                ("leg_reference", 3, max(1, len(structure.leg_sides))),   # vertex x, is the base, sign
                ("weights", len(TERMS), 1)):     # in planner.nlp.cost.TERMS order
            p.add(name, rows, cols)
        for name, rows, cols in (("foothold_s", new, 1), ("base", 2, knot_count), ("air", 2, schedule.air_count),
                                 ("forces3", 6 * VERTICES, len(three)), ("forces2", 4 * VERTICES, len(two)),
                                 ("forces_td", 4 * VERTICES, len(touchdowns)), ("sigma", 1, knot_count)):
            x.add(name, rows, cols)
        self.force_column = {k: ("forces3", j) for j, k in enumerate(three)}
        self.force_column.update({k: ("forces2", j) for j, k in enumerate(two)})
        self.touchdown_column = {k: j for j, k in enumerate(touchdowns)}
        self.indices = Indices(self)
        self.report = defaultdict(list)     # name -> [(knot ids, Body)], filled by the families
        self.rows = [rows for family in FAMILIES for rows in family.constrain(self)]
        self.lbg = np.concatenate([r.lb for r in self.rows])
        self.ubg = np.concatenate([r.ub for r in self.rows])
        self.row_block = np.concatenate([[b] * len(r.lb) for b, r in enumerate(self.rows)]).astype(int)
        self.row_knot = np.concatenate([r.knots for r in self.rows])
        self.costs = cost_bodies(self)      # [(term name, Body)]
        self.assembly = Assembly(self.indices.nx, self.indices.np, [r.body for r in self.rows],
                                 [(body, self.indices.p("weights")[TERMS.index(name), 0]) for name, body in self.costs])

    # --- templates for the families ---------------------------------------------------------------

    def loaded_footholds(self, k):
        """The footholds of knot ``k``'s loaded contacts, in leg order."""
        knot = self.knots[k]
        return [knot.footholds[leg] for leg in knot.support]

    def carried_footholds(self, k):
        """At touchdown knot ``k``: the footholds of the two legs that carried the swing it ends."""
        knot = self.knots[k]
        swing_leg = self.schedule.swings[knot.swing][0]
        return [knot.footholds[leg] for leg in knot.support if leg != swing_leg]

    def view(self, knots, template=None, prefix=""):
        """A `KnotView` of ``knots`` (one per call), on ``template`` or a new one."""
        template = Template(len(knots), self.indices.nx) if template is None else template
        return KnotView(self, template, knots, prefix)

    def foothold_points(self):
        """(template, points 2 x 1): every foothold's contact point, one call per foothold."""
        template = Template(len(self.schedule.segments), self.indices.nx)
        fields = template.field("foothold", self.indices.pad_of_foothold.T)
        return template, pad_points(fields)

    # --- numeric interface ----------------------------------------------------------------------

    def _function(self, name, outputs):
        """(x, p) -> named outputs, each ``(Body)`` evaluated over its calls (rows x calls)."""
        a = self.assembly
        return ca.Function(name, [a.x, a.p], [body.values(a.v) for body in outputs.values()], ["x", "p"], list(outputs))

    @cached_property
    def terms_function(self):
        """(x, p) -> the unweighted value of every cost term, in `TERMS` order."""
        a = self.assembly
        values = {name: 0 for name in TERMS}
        for name, body in self.costs:
            values[name] = values[name] + ca.sum2(ca.sum1(body.values(a.v)))
        return ca.Function("climb_cost_terms", [a.x, a.p], [ca.vertcat(*[values[n] for n in TERMS])],
                           ["x", "p"], ["terms"])

    @cached_property
    def _positions(self):
        """``{name: Body}`` of the com, base and pads (2 legs) at every knot."""
        view = self.view(range(len(self.knots)))
        com, base, pads = view.com, view.base, ca.vec(view.pads)
        return {"com": Body("climb_com", view.template, com), "base": Body("climb_base", view.template, base),
                "pads": Body("climb_pads", view.template, pads)}

    @cached_property
    def report_function(self):
        """(x, p) -> the per-knot quantities of the plan: com, pads, foothold points and the families' reports.

        Outputs are named; a family's report ``name`` with several blocks gives ``name_0``, ``name_1``, ...
        (their knot ids are in `report_knots`).
        """
        template, points = self.foothold_points()
        outputs = {"com": self._positions["com"], "pads": self._positions["pads"],
                   "footholds": Body("climb_footholds", template, points)}
        for name, blocks in self.report.items():
            for b, (_, body) in enumerate(blocks):
                outputs[f"{name}_{b}"] = body
        return self._function("climb_report", outputs)

    @cached_property
    def report_knots(self):
        """``{output name: knot ids}`` of the blocked outputs of `report_function`."""
        return {f"{name}_{b}": ids for name, blocks in self.report.items() for b, (ids, _) in enumerate(blocks)}

    @cached_property
    def positions_function(self):
        """(x, p) -> com (2 x knots), base (2 x knots), pads (2 legs x knots): what the iteration hook streams."""
        return self._function("climb_positions", self._positions)

    @cached_property
    def positions_linearization(self):
        """(x, p) -> (d positions / dx, positions), positions = vec(com, base, pads) of `positions_function`.

        Positions are affine in x for fixed p (COM and pads are linear in base, foothold arc
        parameters and air-pad variables), so one evaluation per solve gives an exact map.
        """
        a, bodies = self.assembly, list(self._positions.values())
        size = sum(b.size * b.count for b in bodies)
        stacked, jacobian = a.jacobian(bodies, size)
        return ca.Function("climb_positions_linearization", [a.x, a.p], [jacobian, stacked],
                           ["x", "p"], ["jacobian", "positions"])

    @cached_property
    def nlp_functions(self):
        """``(nlp, grad_f, jac_g, hess_lag)`` for Ipopt (`planner.nlp.assembly.Assembly.nlp_functions`)."""
        return self.assembly.nlp_functions()


CACHED_KNOTS = 1000   # knots of the structures whose transcription and solvers stay built (`planner.nlp.recent`)
_CACHE = Recent(CACHED_KNOTS, lambda structure: len(structure.schedule.knots))


def transcription_cache():
    """The structures whose transcription is built (a read-only view of the cache)."""
    return _CACHE.keys()


def transcription_for(structure):
    """The cached `Transcription` of ``structure`` (built on first request)."""
    return _CACHE.get_or_build(structure, lambda: Transcription(structure))
