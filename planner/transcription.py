"""The 3-2-3 gait as one NLP: decision variables, parameters, constraint families, cost (DESIGN.md).

`Transcription(structure)` builds, once per `Structure`, the SX expressions of
every knot from the `models` twins (each constraint family maps its twin over
the knots where it applies, `planner/constraints/`) and the cost
(`planner.cost`). Everything numeric (terrain geometry, masses, margins,
disturbance box, cost weights) is an NLP parameter, so a new scenario with the
same structure re-uses the transcription and the Ipopt solver built from it
(`transcription_for` and `planner.solve` cache both by structure).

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

from .body import squared_radius_of_gyration
from .constraints import FAMILIES
from .cost import TERMS, cost_terms
from .layout import Layout

VERTICES = 4   # corners of the disturbance box (Or & Rimon Thm. 2)


@dataclass(frozen=True)
class Structure:
    """What the NLP's shape depends on; equal structures share one built solver."""

    schedule: object          # planner.schedule.Schedule
    base_planes: tuple        # per knot: terrain segments whose half-planes the base stays above
    pad_planes: tuple         # per air knot: the same for the swinging pad
    base_discs: tuple = ()    # (knot, terrain vertex): a peak the base passes between knot and knot + 1
    pad_discs: tuple = ()     # (knot, terrain vertex): the same for the swinging pad
    leg_ends: tuple = ()      # (knot, leg, terrain vertex): a peak kept below the leg at that knot
    leg_middles: tuple = ()   # the same between knot and knot + 1 (Bernstein middle rows)
    strong_modes: tuple = ()  # (knot, instant, box vertex, mode): strong-equilibrium rows (`planner.strong_selection`)


class KnotSymbols:
    """The symbolic state of one knot, as the constraint families see it."""

    def __init__(self, id, knot, base, pads, com, rho2, support, forces, sigma, carried=None):
        self.id, self.knot = id, knot
        self.base, self.pads, self.com = base, pads, com
        self.rho2 = rho2            # squared radius of gyration of the locked body (`planner.body`)
        self.points, self.normals, self.mu = support.points, support.normals, support.mu
        self.support_s, self.support_length = support.s, support.length
        self.forces, self.sigma = forces, sigma
        self.carried = carried      # touchdown knots: the `Support` of the legs that carried the swing


@dataclass
class Support:
    """Symbolic loaded contacts: points, normals, mu (2 x k, 1 x k), arc parameters and segment lengths."""

    points: object
    normals: object
    mu: object
    s: list
    length: list
    forces: object = None


class Transcription:
    """The NLP of one `Structure`: variables, parameters, constraint rows, cost terms, report functions."""

    def __init__(self, structure):
        self.structure = structure
        self.schedule = schedule = structure.schedule
        self.knots = schedule.knots
        self.vertices = VERTICES
        x, p = Layout("x"), Layout("p")
        self.x_layout, self.p_layout = x, p
        footholds = len(schedule.segments)
        new = footholds - schedule.start_count
        knot_count = len(self.knots)
        three = [i for i, k in enumerate(self.knots) if len(k.support) == 3]
        two = [i for i, k in enumerate(self.knots) if len(k.support) == 2]
        touchdowns = [i for i, k in enumerate(self.knots) if k.touchdown]

        # parameters: the numbers of a scenario (planner.solve.parameters fills them)
        self.params = {
            "origin": p.add("origin", 2, footholds),        # first vertex of each foothold's segment [m]
            "direction": p.add("direction", 2, footholds),  # unit direction of that segment
            "length": p.add("length", 1, footholds),        # its length [m]
            "normal": p.add("normal", 2, footholds),        # its unit normal, into the body
            "mu": p.add("mu", 1, footholds),                # its friction coefficient
            "start_s": p.add("start_s", schedule.start_count),
            "masses": p.add("masses", 2),                   # base, one pad [kg]
            "base_inertia": p.add("base_inertia"),          # [kg m^2]
            "pad_curvature": p.add("pad_curvature"),        # kappa_B [1/m], inf for a point pad
            "box": p.add("box", 3, VERTICES),               # (p, -1, q) of each box vertex
            "lambda_margin": p.add("lambda_margin"),
            "kappa_margin": p.add("kappa_margin"),
            "strong_margin": p.add("strong_margin"),
            "sliding_tolerance": p.add("sliding_tolerance"),
            "reach": p.add("reach", 2),
            "clearance": p.add("clearance", 2),             # base, swinging pad [m]
            "base_planes": p.add("base_planes", 4, max(1, sum(map(len, structure.base_planes)))),
            "pad_planes": p.add("pad_planes", 4, max(1, sum(map(len, structure.pad_planes)))),
            "base_discs": p.add("base_discs", 4, max(1, len(structure.base_discs))),   # vertex, c0, c1
            "pad_discs": p.add("pad_discs", 4, max(1, len(structure.pad_discs))),
            "leg_vertex": p.add("leg_vertex", 2, max(1, len(structure.leg_ends) + len(structure.leg_middles))),
            "weights": p.add("weights", len(TERMS)),        # in planner.cost.TERMS order
        }
        self.vars = {
            "foothold_s": x.add("foothold_s", new),
            "base": x.add("base", 2, knot_count),
            "air": x.add("air", 2, schedule.air_count),
            "forces3": x.add("forces3", 6 * VERTICES, len(three)),
            "forces2": x.add("forces2", 4 * VERTICES, len(two)),
            "forces_td": x.add("forces_td", 4 * VERTICES, len(touchdowns)),
            "sigma": x.add("sigma", 1, knot_count),
        }
        self.force_column = {k: ("forces3", j) for j, k in enumerate(three)}
        self.force_column.update({k: ("forces2", j) for j, k in enumerate(two)})
        self.touchdown_column = {k: j for j, k in enumerate(touchdowns)}
        self.knot_symbols = self._knot_symbols()
        self.report = defaultdict(list)     # name -> [(knot ids, SX columns)], filled by the families
        self.rows = [rows for family in FAMILIES for rows in family.constrain(self)]
        self.g = ca.vertcat(*[r.g for r in self.rows])
        self.lbg = np.concatenate([r.lb for r in self.rows])
        self.ubg = np.concatenate([r.ub for r in self.rows])
        self.row_block = np.concatenate([[b] * len(r.lb) for b, r in enumerate(self.rows)]).astype(int)
        self.row_knot = np.concatenate([r.knots for r in self.rows])
        self.terms = cost_terms(self)
        self.objective = sum(weight * value for _, weight, value in self.terms)

    # --- symbolic state -------------------------------------------------------------------------

    def foothold_s(self, foothold):
        """Symbolic arc parameter of ``foothold`` along its segment (a parameter for start footholds)."""
        start = self.structure.schedule.start_count
        return self.params["start_s"][foothold] if foothold < start else self.vars["foothold_s"][foothold - start]

    def foothold_point(self, foothold):
        """Symbolic contact point of ``foothold``: its segment's origin + s * direction."""
        return self.params["origin"][:, foothold] + self.foothold_s(foothold) * self.params["direction"][:, foothold]

    def support(self, footholds):
        """The `Support` of the contacts on ``footholds``."""
        return Support(points=ca.horzcat(*[self.foothold_point(f) for f in footholds]),
                       normals=ca.horzcat(*[self.params["normal"][:, f] for f in footholds]),
                       mu=ca.horzcat(*[self.params["mu"][:, f] for f in footholds]),
                       s=[self.foothold_s(f) for f in footholds],
                       length=[self.params["length"][:, f] for f in footholds])

    def _knot_symbols(self):
        masses = self.params["masses"]
        legs = len(self.knots[0].footholds)
        total = masses[0] + legs * masses[1]
        symbols = []
        for i, knot in enumerate(self.knots):
            base = self.vars["base"][:, i]
            pads = ca.horzcat(*[self.vars["air"][:, knot.air] if foothold is None else self.foothold_point(foothold)
                                for foothold in knot.footholds])
            com = (masses[0] * base + masses[1] * ca.sum2(pads)) / total   # legs are massless (Sec. VI-C)
            rho2 = squared_radius_of_gyration(com, base, [pads[:, leg] for leg in range(legs)], masses[0],
                                              masses[1], self.params["base_inertia"])
            block, column = self.force_column[i]
            sigma = self.vars["sigma"][i]
            carried = None
            if knot.touchdown:
                swing_leg = self.schedule.swings[knot.swing][0]
                carried = self.support([knot.footholds[leg] for leg in knot.support if leg != swing_leg])
                carried.forces = (ca.reshape(self.vars["forces_td"][:, self.touchdown_column[i]], 4, VERTICES)
                                  + sigma)
            symbols.append(KnotSymbols(
                i, knot, base, pads, com, rho2, self.support([knot.footholds[leg] for leg in knot.support]),
                ca.reshape(self.vars[block][:, column], 2 * len(knot.support), VERTICES) + sigma, sigma, carried))
        return symbols

    # --- numeric interface ----------------------------------------------------------------------

    @cached_property
    def terms_function(self):
        """(x, p) -> the unweighted value of every cost term, in `terms` order."""
        return ca.Function("climb_cost_terms", [self.x_layout.vector(), self.p_layout.vector()],
                           [ca.vertcat(*[value for _, _, value in self.terms])], ["x", "p"], ["terms"])

    @cached_property
    def report_function(self):
        """(x, p) -> the per-knot quantities of the plan: com, pads, foothold points and the families' reports.

        Outputs are named; a family's report ``name`` with several blocks gives ``name_0``, ``name_1``, ...
        (their knot ids are in `report_knots`).
        """
        outputs = {
            "com": ca.horzcat(*[s.com for s in self.knot_symbols]),
            "pads": ca.horzcat(*[ca.vec(s.pads) for s in self.knot_symbols]),
            "footholds": ca.horzcat(*[self.foothold_point(f) for f in range(len(self.schedule.segments))]),
        }
        for name, blocks in self.report.items():
            for b, (_, expr) in enumerate(blocks):
                outputs[f"{name}_{b}"] = expr
        return ca.Function("climb_report", [self.x_layout.vector(), self.p_layout.vector()], list(outputs.values()),
                           ["x", "p"], list(outputs))

    @cached_property
    def report_knots(self):
        """``{output name: knot ids}`` of the blocked outputs of `report_function`."""
        return {f"{name}_{b}": ids for name, blocks in self.report.items() for b, (ids, _) in enumerate(blocks)}

    @cached_property
    def positions_function(self):
        """(x, p) -> com (2 x knots), base (2 x knots), pads (2 legs x knots): what the iteration hook streams."""
        return ca.Function("climb_positions", [self.x_layout.vector(), self.p_layout.vector()],
                           [ca.horzcat(*[s.com for s in self.knot_symbols]), self.vars["base"],
                            ca.horzcat(*[ca.vec(s.pads) for s in self.knot_symbols])],
                           ["x", "p"], ["com", "base", "pads"])

    @cached_property
    def positions_linearization(self):
        """(x, p) -> (d positions / dx, positions), positions = vec(com, base, pads) of `positions_function`.

        Positions are affine in x for fixed p (COM and pads are linear in base, foothold arc
        parameters and air-pad variables), so one evaluation per solve gives an exact map.
        """
        x, p = self.x_layout.vector(), self.p_layout.vector()
        stacked = ca.vertcat(*[ca.vec(out) for out in self.positions_function(x, p)])
        return ca.Function("climb_positions_linearization", [x, p], [ca.jacobian(stacked, x), stacked],
                           ["x", "p"], ["jacobian", "positions"])


_CACHE = {}


def transcription_for(structure):
    """The cached `Transcription` of ``structure`` (built on first request)."""
    if structure not in _CACHE:
        _CACHE[structure] = Transcription(structure)
    return _CACHE[structure]
