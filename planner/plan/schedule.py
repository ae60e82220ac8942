"""The 3-2-3 gait laid out in phases and knots (Rimon et al. Sec. VI-C, Fig. 10).

For every swing the plan has a three-legged *stance* phase, in which the center
of mass moves towards the two-leg equilibrium line of the legs that stay, then
a *swing* phase whose first knot is the liftoff configuration (center of mass
on that line, the lifted pad still at its old foothold) and whose other knots
carry the pad through the air. A final stance phase follows the last swing; the
first knot of every stance phase after a swing is the touchdown configuration.

A `Schedule` is pure structure (indices, no numbers): it decides which foothold
every pad uses at every knot. Footholds ``0 .. legs-1`` are the start footholds;
foothold ``legs + j`` is where swing ``j`` puts its leg down.
"""

from dataclasses import dataclass
from functools import cached_property

STANCE, LIFTOFF, SWING = "stance", "liftoff", "swing"


@dataclass(frozen=True)
class Knot:
    """One configuration of the plan.

    phase, index : int          # phase number and position inside it
    kind : str                  # STANCE (three legs loaded), LIFTOFF or SWING (two legs loaded)
    footholds : tuple           # foothold per leg; None for the pad in the air
    support : tuple             # legs whose pads carry load
    swing : int | None          # the swing this knot belongs to or, for a touchdown knot, ends
    air : int | None            # index of this knot's air-pad variable (SWING knots after liftoff)
    touchdown : bool            # first knot of a stance phase after a swing
    """

    phase: int
    index: int
    kind: str
    footholds: tuple
    support: tuple
    swing: int | None = None
    air: int | None = None
    touchdown: bool = False

    @property
    def lifted_leg(self):
        """The leg whose pad does not carry load, or None at a three-legged knot."""
        free = [leg for leg in range(len(self.footholds)) if leg not in self.support]
        return free[0] if free else None


@dataclass(frozen=True)
class Phase:
    kind: str                   # STANCE or SWING
    swing_leg: int | None       # the leg that moves (SWING phases)
    knots: tuple                # global knot indices


@dataclass(frozen=True)
class Schedule:
    """Phases, knots and foothold segments of one gait; hashable, so it keys the solver cache."""

    segments: tuple             # terrain segment of every foothold
    start_count: int            # footholds 0 .. start_count-1 are fixed start footholds
    swings: tuple               # (leg, foothold) per swing
    phases: tuple
    knots: tuple

    @property
    def air_count(self):
        return sum(knot.air is not None for knot in self.knots)

    def swinging_leg(self, k):
        """The leg whose pad moves on the interval from knot ``k`` to knot ``k + 1`` (None when no pad moves)."""
        for knot in (self.knots[k + 1], self.knots[k]):
            if knot.air is not None:
                return knot.lifted_leg
        return None

    def pad_clearances(self, k, pad_clearance):
        """(at knot k, at knot k + 1) [m] the swinging pad's required clearance on that interval: 0 at a
        foothold (liftoff, touchdown), ``pad_clearance`` at an air knot, linear in between (`planner.plan.motion`)."""
        return tuple(0.0 if self.knots[j].air is None else pad_clearance for j in (k, k + 1))

    def liftoff_knot(self, swing):
        """Global index of the liftoff knot of swing ``swing``."""
        return self._liftoff_knots[swing]

    @cached_property
    def _liftoff_knots(self):
        return {k.swing: i for i, k in enumerate(self.knots) if k.kind == LIFTOFF}


def build_schedule(scenario):
    """The `Schedule` of ``scenario``: phases and knots of its 3-2-3 gait."""
    legs = scenario.robot.legs
    segments = [f.segment for f in scenario.start]
    current = list(range(legs))
    phases, knots, swings = [], [], []
    stance_knots, swing_knots = scenario.knots.stance, scenario.knots.swing
    air = 0

    def add_stance(touchdown_of):
        indices = []
        for i in range(stance_knots):
            indices.append(len(knots))
            knots.append(Knot(len(phases), i, STANCE, tuple(current), tuple(range(legs)),
                              swing=touchdown_of if i == 0 else None, touchdown=i == 0 and touchdown_of is not None))
        phases.append(Phase(STANCE, None, tuple(indices)))

    add_stance(None)
    for swing, (leg, target) in enumerate(scenario.swing_targets()):
        support = tuple(other for other in range(legs) if other != leg)
        indices = [len(knots)]
        knots.append(Knot(len(phases), 0, LIFTOFF, tuple(current), support, swing=swing))
        for i in range(1, swing_knots):
            indices.append(len(knots))
            footholds = tuple(None if other == leg else current[other] for other in range(legs))
            knots.append(Knot(len(phases), i, SWING, footholds, support, swing=swing, air=air))
            air += 1
        phases.append(Phase(SWING, leg, tuple(indices)))
        segments.append(target)
        current[leg] = len(segments) - 1
        swings.append((leg, current[leg]))
        add_stance(swing)
    return Schedule(tuple(segments), legs, tuple(swings), tuple(phases), tuple(knots))
