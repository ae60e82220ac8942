"""An independent physics-engine cross-check of `models.strong_equilibrium` with MuJoCo.

Strong equilibrium (Pang & Trinkle) claims that *every* solution of the rigid
contact problem from rest is static; weak-only equilibrium (Or & Rimon) claims
static forces exist but some mode starts a motion. A physics engine from rest
picks one solution, so the checks are: strong => MuJoCo holds still; not even
weak => MuJoCo moves; weak-only => MuJoCo usually moves (it is allowed to hold,
because the engine may pick the static solution; the fraction is reported).

The model, per stance and wrench (no code of `models` is used to build or judge it):

* one rigid body (the plan's lumped body "locked"), frame at the COM, mass M and
  rotational inertia I = M rho^2. For the stances, rho is the RMS distance of the
  contacts from the COM, the default of `strong_equilibrium`; for the shipped plans,
  the plan's locked-body radius of gyration (`planner.plan.body.radius_of_gyration`: base
  and pads as point masses plus the base inertia), passed to both sides, so both
  always use the same body;
* planar: joints slide x, slide z, hinge about -y. The planar (x, y) of the
  project is MuJoCo's (x, z); the hinge axis is -y so that a positive angle and a
  positive torque are counter-clockwise in the planar frame (x cross z = -y);
* external wrench: MuJoCo gravity (0, 0, -g) gives M g (0, -1); the rest of the
  weight-relative `Wrench` (force (p, -1) + (0, 1), torque q) goes into a constant
  ``xfrc_applied`` at the COM, times M g (a torque q becomes -q M g about world y);
* each contact: a sphere of radius `RADIUS` (3 mm) on the body, its centre at
  point + RADIUS * normal, touching a MuJoCo plane (a half-space) through the contact
  point whose z-axis is the contact normal. Each sphere is paired with its own
  plane only (explicit ``<pair>``, every geom has contype = conaffinity = 0): the
  planes are infinite and would otherwise cut the other pads. The spheres start
  exactly touching (distance 0, no penetration, no gap), at rest.

Contact settings, and why:

* ``cone="elliptic"``, ``condim=3``, ``friction = mu`` (first component; the second
  tangent direction is out of the plane and carries no load): the exact Coulomb
  cone, as in the LPs; a pyramidal cone would be a different friction law.
* ``solref = "0.005 1"`` (time constant 5 ms, critically damped) with
  ``timestep = 2.5e-4`` s: stiff, so the settling penetration under load is ~1e-7 m,
  far below the "holds" threshold. The step is 1/20 of the time constant: at 1/8
  (timeconst 2 ms, step 2.5e-4) a wedged three-contact stance chattered (contacts
  flickering on and off) and crept ~4 mm in 0.8 s although it is strongly balanced;
  at 1/20 and finer it holds to ~1e-5 m. MuJoCo needs timeconst >= 2 steps at the
  very least; stiff contacts need more.
* ``solimp = "0.99 0.999 0.001"``: impedance near 1, so the soft-constraint
  regularisation (the share of the unconstrained acceleration that leaks through)
  is ~1 %. Friction rows have no position reference in MuJoCo, only a velocity one,
  so a sticking pad creeps at a velocity proportional to that leak;
  ``impratio = 10`` makes the friction rows 10x stiffer than the normal rows and cuts
  that creep tenfold (to ~5e-6 m in 0.8 s on the stairs stance).
* ``margin = 1e-9`` m: a sphere exactly touching its plane (distance 0, or +1e-17 by
  rounding) is then detected at the first step; with margin 0 only some pads were
  detected at once and the body dropped onto the others.
* integrator ``implicitfast`` (the recommended default; the body has no joint
  damping, so it acts like semi-implicit Euler here).

Verdict: the body is simulated for `DURATION` s; "holds" when the maximum COM
displacement and the maximum rotation times rho both stay below `HOLD` (1e-4 m);
"moves" when one exceeds `MOVE` (5e-3 m) (the run stops there). In between is
undecided and fails the strong and not-weak checks.
"""

import math
import time
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from models import Contact, Wrench                              # noqa: E402
from models.contact_modes import strong_margin, strongly_balanced   # noqa: E402
from models.equilibrium import in_equilibrium                   # noqa: E402
from models.strong_equilibrium import strong_equilibrium        # noqa: E402
from planner.inputs.stance import load_stance                          # noqa: E402

G = 9.81
RADIUS = 0.003          # [m] pad sphere
TIMESTEP = 2.5e-4       # [s]
TIMECONST = 0.005       # [s] solref[0]
SOLIMP = "0.99 0.999 0.001"
IMPRATIO = 10.0
MARGIN = 1e-9           # [m]
DURATION = 0.8          # [s]
HOLD = 1e-4             # [m]
MOVE = 5e-3             # [m]
STANCES = Path(__file__).resolve().parents[2] / "scenarios" / "stances"


def _rho(contacts, com):
    return math.sqrt(sum((c.point[0] - com[0]) ** 2 + (c.point[1] - com[1]) ** 2 for c in contacts) / len(contacts))


def _xml(contacts, com, mass, rho):
    mass = float(mass)
    inertia = mass * rho * rho
    cx, cy = map(float, com)
    planes, pads, pairs = [], [], []
    for i, c in enumerate(contacts):
        (px, py), (nx, ny) = map(float, c.point), map(float, c.normal)
        planes.append(f'<geom name="ground{i}" type="plane" size="0 0 1" pos="{px!r} 0 {py!r}" '
                      f'zaxis="{nx!r} 0 {ny!r}" contype="0" conaffinity="0"/>')
        pads.append(f'<geom name="pad{i}" type="sphere" size="{RADIUS}" mass="0" contype="0" conaffinity="0" '
                    f'pos="{px + RADIUS * nx - cx!r} 0 {py + RADIUS * ny - cy!r}"/>')
        pairs.append(f'<pair geom1="pad{i}" geom2="ground{i}" condim="3" friction="{float(c.mu)!r} {float(c.mu)!r} 0 0 0" '
                     f'solref="{TIMECONST} 1" solimp="{SOLIMP}" margin="{MARGIN}"/>')
    newline = "\n"
    return f"""<mujoco>
  <option timestep="{TIMESTEP}" gravity="0 0 {-G}" cone="elliptic" impratio="{IMPRATIO}" integrator="implicitfast"/>
  <worldbody>
    {newline.join(planes)}
    <body name="body" pos="{cx!r} 0 {cy!r}">
      <inertial pos="0 0 0" mass="{mass!r}" diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 0 1"/>
      <joint name="theta" type="hinge" axis="0 -1 0"/>
      {newline.join(pads)}
    </body>
  </worldbody>
  <contact>
    {newline.join(pairs)}
  </contact>
</mujoco>"""


class Run:
    """One MuJoCo run: max COM displacement [m], max |rotation| * rho [m], per-pad final normal gap [m],
    final (x, y) COM displacement [m] and rotation [rad] (CCW +, planar frame)."""

    def __init__(self, displacement, rotation, gaps, time, final=(0.0, 0.0, 0.0)):
        self.displacement, self.rotation, self.gaps, self.time = displacement, rotation, gaps, time
        self.final = final

    @property
    def motion(self):
        return max(self.displacement, self.rotation)

    @property
    def holds(self):
        return self.motion < HOLD

    @property
    def moves(self):
        return self.motion > MOVE

    def __repr__(self):
        return (f"Run(displacement={self.displacement:.3g} m, rotation*rho={self.rotation:.3g} m, "
                f"gaps={[f'{g:.3g}' for g in self.gaps]}, t={self.time:.3g} s)")


def simulate(contacts, com, wrench, mass=1.0, duration=DURATION, radius_of_gyration=None):
    """Run the body from rest; ``radius_of_gyration`` [m] rho (I = M rho^2), by default `_rho` (RMS of the contacts)."""
    rho = float(_rho(contacts, com) if radius_of_gyration is None else radius_of_gyration)
    model = mujoco.MjModel.from_xml_string(_xml(contacts, com, mass, rho))
    data = mujoco.MjData(model)
    body = model.body("body").id
    weight = mass * G
    (fx, fy), tau = wrench.force, wrench.torque
    data.xfrc_applied[body] = [fx * weight, 0.0, (fy + 1.0) * weight, 0.0, -tau * weight, 0.0]
    displacement = rotation = 0.0
    for _ in range(int(round(duration / model.opt.timestep))):
        mujoco.mj_step(model, data)
        displacement = max(displacement, math.hypot(data.qpos[0], data.qpos[1]))
        rotation = max(rotation, abs(data.qpos[2]) * rho)
        if max(displacement, rotation) > MOVE:
            break
    gaps = []
    for i, c in enumerate(contacts):
        centre = data.geom_xpos[model.geom(f"pad{i}").id]
        n = np.array(c.normal)
        gaps.append(float((np.array([centre[0], centre[2]]) - np.array(c.point)) @ n - RADIUS))
    return Run(displacement, rotation, gaps, float(data.time), tuple(float(v) for v in data.qpos[:3]))


def _verdict(contacts, com, wrench):
    r = strong_equilibrium(contacts, com, wrench)
    return "strong" if r.strong else ("weak" if r.weak else "not")


# ------------------------------------------------------------ the stairs stance

def test_stairs_liftoff_strong_holds_weak_tips_about_the_tread_pad():
    """Issue: a weakly stable stance found by the test and confirmed to move in MuJoCo; a strongly stable one
    that holds. p = -0.05: strong, holds. p = +0.05: weak only, mode (separate, stick): the riser pad lifts
    off and the body pivots about the tread pad."""
    stance = load_stance(STANCES / "stairs_liftoff.toml")
    riser, tread = stance.contacts
    seen = set()
    for wrench in stance.box.vertices():
        result = strong_equilibrium(stance.contacts, stance.com, wrench)
        run = simulate(stance.contacts, stance.com, wrench)
        assert result.weak
        if result.strong:
            seen.add("strong")
            assert run.holds, (wrench, run)
        else:
            seen.add("weak")
            assert result.mode_names == (("separate", "stick"),), (wrench, result.mode_names)
            assert run.moves, (wrench, run)
            # The riser sphere has lifted off its plane (~0.8 mm when the COM has moved 5 mm); the tread
            # sphere is still on its plane.
            assert run.gaps[0] > 5e-4, (wrench, run)
            assert abs(run.gaps[1]) < 1e-4, (wrench, run)
    assert seen == {"strong", "weak"}


def test_stairs_liftoff_tread_pad_sticks_while_the_body_tips():
    """In the weak case the tread pad sticks: its contact point barely moves along the tread while the riser
    pad has separated by millimetres (a pivot, not a slide)."""
    stance = load_stance(STANCES / "stairs_liftoff.toml")
    com = stance.com
    wrench = Wrench.from_box_point(0.05, -0.02)
    assert _verdict(stance.contacts, com, wrench) == "weak"
    rho = _rho(stance.contacts, com)
    model = mujoco.MjModel.from_xml_string(_xml(stance.contacts, com, 1.0, rho))
    data = mujoco.MjData(model)
    data.xfrc_applied[1] = [0.05 * G, 0.0, 0.0, 0.0, 0.02 * G, 0.0]
    while data.time < DURATION and abs(data.qpos[2]) * rho < MOVE:
        mujoco.mj_step(model, data)
    tread = stance.contacts[1]
    centre = data.geom_xpos[model.geom("pad1").id]
    start = np.array(tread.point) + RADIUS * np.array(tread.normal)
    slip = abs((np.array([centre[0], centre[2]]) - start) @ np.array(tread.tangent))
    riser = stance.contacts[0]
    lift = (np.array(data.geom_xpos[model.geom("pad0").id])[[0, 2]] - np.array(riser.point)) @ np.array(riser.normal)
    lift -= RADIUS
    # Rolling a 3 mm sphere through the angle moves its centre by RADIUS * angle along the tread; allow that.
    assert slip < 0.05 * lift + RADIUS * abs(data.qpos[2]) + 1e-5, (slip, lift, data.qpos)
    assert data.qpos[2] < 0.0          # clockwise: tipping to the right about the tread pad


# ------------------------------------------------------------ random stances

def _random_stance(rng):
    k = int(rng.integers(2, 4))
    xs = np.sort(rng.uniform(0.0, 1.2, k))
    contacts = []
    for x in xs:
        angle = math.radians(rng.uniform(-85.0, 85.0))       # slope of the terrain at the pad
        contacts.append(Contact((float(x), float(rng.uniform(-0.2, 0.4))), (-math.sin(angle), math.cos(angle)),
                                float(rng.uniform(0.2, 1.0))))
    com = (float(rng.uniform(xs[0] - 0.2, xs[-1] + 0.2)), float(rng.uniform(0.3, 1.2)))
    wrench = Wrench.from_box_point(float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-0.05, 0.05)))
    return contacts, com, wrench


def _robust_verdict(contacts, com, wrench, d=0.02, dp=0.02, dq=0.01, verdict=None):
    """The verdict (``verdict`` if already known), or None when a slightly moved COM (+-d per axis) or wrench
    (p +- dp, q +- dq) changes it."""
    verdict = _verdict(contacts, com, wrench) if verdict is None else verdict
    (p, _), q = wrench.force, wrench.torque
    for dx, dy, ddp, ddq in ((d, 0, 0, 0), (-d, 0, 0, 0), (0, d, 0, 0), (0, -d, 0, 0),
                             (0, 0, dp, dq), (0, 0, -dp, -dq), (0, 0, dp, -dq), (0, 0, -dp, dq)):
        if _verdict(contacts, (com[0] + dx, com[1] + dy), Wrench.from_box_point(p + ddp, q + ddq)) != verdict:
            return None
    return verdict


def _stairs_like_stance(rng):
    """The stairs liftoff stance jittered (pads +-5 cm, slopes +-8 deg, mu +-0.15, COM, wrench): the uniform
    stances above are rarely weak-only away from a boundary, these often are (a riser and a tread pad)."""
    stance = load_stance(STANCES / "stairs_liftoff.toml")
    contacts = []
    for c in stance.contacts:
        angle = math.atan2(-c.normal[0], c.normal[1]) + math.radians(rng.uniform(-8.0, 8.0))
        contacts.append(Contact((c.point[0] + float(rng.uniform(-0.05, 0.05)), c.point[1] + float(rng.uniform(-0.05, 0.05))),
                                (-math.sin(angle), math.cos(angle)), c.mu + float(rng.uniform(-0.15, 0.15))))
    com = (stance.com[0] + float(rng.uniform(-0.3, 0.3)), stance.com[1] + float(rng.uniform(-0.5, 0.3)))
    wrench = Wrench.from_box_point(float(rng.uniform(-0.1, 0.15)), float(rng.uniform(-0.05, 0.05)))
    return contacts, com, wrench


def _agrees(verdict, run, creep_ok=False):
    """Whether MuJoCo's run is what ``verdict`` demands: strong holds (or, with ``creep_ok``, does not move),
    not-weak moves. A weak-only stance may do either (`_check_agreement` counts how many move)."""
    if verdict == "strong":
        return not run.moves if creep_ok else run.holds
    return verdict == "not" and run.moves


def _random_agreement(seed, count, draw=_random_stance, creep_ok=False):
    """``count`` seeded stances simulated in MuJoCo, by verdict, leaving out those near a region boundary.

    Near a boundary MuJoCo's soft contacts may legitimately disagree with the rigid model, so a stance whose
    verdict a slight change of COM or wrench flips (`_robust_verdict`, 8 more enumerations) is left out.
    That excuse is only needed where MuJoCo disagrees: a strong or not-weak stance whose run agrees passes
    whether or not it is near a boundary, so the 8 enumerations are run only for a disagreement and for the
    weak-only stances (whose share that move is asserted, so the robust ones alone count there). A stance
    fails `_check_agreement` exactly when it did with the filter applied to every draw, and 4-6x fewer
    enumerations run (the 200 random stances: ~125 s -> ~27 s). The ``count`` stances now include the
    boundary ones that agree (about 1 in 12), so slightly fewer are away from a boundary: for seed 7, 184 of
    200 (was 200 of 200, from 223 draws); still 10 weak-only stances there (was 11)."""
    rng = np.random.default_rng(seed)
    table = {"strong": [], "weak": [], "not": []}
    drawn = 0
    while sum(map(len, table.values())) < count:
        drawn += 1
        contacts, com, wrench = draw(rng)
        verdict = _verdict(contacts, com, wrench)
        run = simulate(contacts, com, wrench)
        if verdict == "weak" or not _agrees(verdict, run, creep_ok):
            if _robust_verdict(contacts, com, wrench, verdict=verdict) is None:
                continue
        table[verdict].append((contacts, com, wrench, run))
    return table, drawn


def _check_agreement(table, creep_ok=False):
    """creep_ok (slow tests only): a strong stance may creep below MOVE instead of holding. Seen on a wedged
    3-contact stance (seed 7): 0.38 / 1.15 / 2.96 mm in 0.8 s at timeconst 2 / 5 / 10 ms, i.e. proportional to
    the contact softness (a rigid-body mode would accelerate at ~g whatever the stiffness). MuJoCo's friction
    rows have no tangential spring, so the statically indeterminate wedge forces come from creep."""
    for contacts, com, wrench, run in table["strong"]:
        assert _agrees("strong", run, creep_ok), ("strong but MuJoCo does not hold", contacts, com, wrench, run)
    for contacts, com, wrench, run in table["not"]:
        assert _agrees("not", run), ("not even weak but MuJoCo does not move", contacts, com, wrench, run)
    weak = table["weak"]
    moved = sum(run.moves for *_, run in weak)
    print(f"\nMuJoCo: strong {sum(r.holds for *_, r in table['strong'])}/{len(table['strong'])} hold, "
          f"weak-only {moved}/{len(weak)} move, not-weak {sum(r.moves for *_, r in table['not'])}/"
          f"{len(table['not'])} move")
    return moved, len(weak)


def test_random_stances_agree_with_mujoco():
    """Seeded stances away from region boundaries: strong holds, not-weak moves, weak-only mostly moves.

    Uniform stances are rarely weak-only away from a boundary (the seed was 20240611, which drew none, so the
    share that moves was asserted of nothing): seed 8 draws two among its 30."""
    table, _ = _random_agreement(seed=8, count=30)
    assert len(table["strong"]) >= 5 and len(table["not"]) >= 5
    moved, weak = _check_agreement(table)
    assert weak >= 2 and moved >= 0.5 * weak   # a weak-only stance may hold (the engine picks the static solution)


def test_stairs_like_stances_agree_with_mujoco():
    """Jittered stairs stances, away from boundaries: the weak-only ones move (the issue's 121 of 123)."""
    table, _ = _random_agreement(seed=3, count=25, draw=_stairs_like_stance)
    assert len(table["strong"]) >= 3 and len(table["weak"]) >= 3
    moved, weak = _check_agreement(table)
    assert moved >= 0.5 * weak


@pytest.mark.slow
def test_many_stairs_like_stances_agree_with_mujoco():
    table, _ = _random_agreement(seed=11, count=150, draw=_stairs_like_stance)
    moved, weak = _check_agreement(table)
    assert weak >= 3 and moved >= 0.5 * weak


@pytest.mark.slow
def test_many_random_stances_agree_with_mujoco():
    table, _ = _random_agreement(seed=7, count=200, creep_ok=True)
    assert len(table["weak"]) >= 3
    moved, weak = _check_agreement(table, creep_ok=True)
    assert moved >= 0.5 * weak


# ------------------------------------------------------------ a point mass

def _point_mass_verdict(contacts, com, wrench):
    """The point mass's verdict from the closed form (`tests/models/test_point_mass.py` checks it against the LPs)."""
    if strongly_balanced(contacts, com, wrench, 0.0):
        return "strong"
    return "weak" if in_equilibrium(contacts, com, wrench) else "not"


def test_point_mass_stances_agree_with_mujoco_at_a_small_inertia():
    """The point mass (radius of gyration 0: its strong equilibrium is the limit of vanishing inertia) against
    MuJoCo bodies of radius of gyration 1 % of the contacts' RMS distance (MuJoCo needs some inertia):
    strong does not move, not-weak moves (free fall, slides and the point mass's spin), on seeded stances
    whose point-mass verdict a 2 cm move of the COM does not change."""
    rng = np.random.default_rng(5)
    seen = {"strong": 0, "weak": 0, "not": 0}
    while sum(seen.values()) < 20:
        contacts, com, wrench = _random_stance(rng)
        if rng.random() < 0.3:
            wrench = Wrench.from_box_point(wrench.force[0], 0.0)
        verdict = _point_mass_verdict(contacts, com, wrench)
        if any(_point_mass_verdict(contacts, (com[0] + dx, com[1] + dy), wrench) != verdict
               for dx, dy in ((0.02, 0), (-0.02, 0), (0, 0.02), (0, -0.02))):
            continue
        seen[verdict] += 1
        rho = 0.01 * math.sqrt(sum((c.point[0] - com[0]) ** 2 + (c.point[1] - com[1]) ** 2 for c in contacts)
                               / len(contacts))
        run = simulate(contacts, com, wrench, radius_of_gyration=rho)
        if verdict != "weak":      # a wedged three-contact stance may creep (`_check_agreement`), not move
            assert _agrees(verdict, run, creep_ok=True), (verdict, contacts, com, wrench, run)
    assert seen["strong"] >= 5 and seen["not"] >= 5, seen


# ------------------------------------------------------------ shipped plans

def _instants(name):
    """Every knot's loaded contacts and every touchdown instant of a shipped plan, with the plan's locked body.

    Returns (scenario, [(label, contacts, legs, com, rho)]): contacts rebuilt as `models.Contact` from the
    knot's point / normal / mu; at a touchdown knot (first knot of a stance phase p > 0) also the instant
    the arriving pad carries nothing yet: the knot's contacts without ``plan.phases[p - 1].swing_leg``, at
    the knot's COM. rho from `planner.plan.body.radius_of_gyration` (the knot's base and pads, scenario.robot).
    """
    from tests.planning import solved

    from planner.plan.body import radius_of_gyration

    solution, plan = solved(name)
    scenario = solution.scenario
    out = []
    for p, i, knot in plan.knots:
        rho = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
        stances = [(f"phase {p} knot {i}, loaded contacts", knot.contacts)]
        if knot.touchdown:
            swung = plan.phases[p - 1].swing_leg
            stances.append((f"phase {p} knot {i}, touchdown instant (leg {swung} carries nothing)",
                            [c for c in knot.contacts if c.leg != swung]))
        for label, loaded in stances:
            out.append((label, [Contact(c.point, c.normal, c.mu) for c in loaded], [c.leg for c in loaded],
                        tuple(map(float, knot.com)), rho))
    return scenario, out


def _zigzag_cases(worst):
    """(label, contacts, com, rho, wrench) of the default plan: per instant, the box vertex with the smallest
    closed-form strong margin (``worst``) or the other three (not ``worst``)."""
    scenario, instants = _instants("zigzag_30")
    cases = []
    for label, contacts, _, com, rho in instants:
        vertices = scenario.disturbance.vertices()
        low = min(range(len(vertices)), key=lambda v: strong_margin(contacts, com, vertices[v], rho).margin)
        cases += [(label, contacts, com, rho, w) for v, w in enumerate(vertices) if (v == low) == worst]
    return cases


def _check_strong_and_holds(cases):
    for label, contacts, com, rho, wrench in cases:
        where = (label, f"p = {wrench.force[0]:g}, q = {wrench.torque:g}", f"rho = {rho:.4g} m")
        result = strong_equilibrium(contacts, com, wrench, radius_of_gyration=rho)
        assert result.strong, (*where, "LP enumeration: not strong", result.weak, result.mode_names)
        run = simulate(contacts, com, wrench, radius_of_gyration=rho)
        assert run.holds, (*where, "strong but MuJoCo does not hold", run)


def test_zigzag_plan_worst_vertex_strong_and_holds_at_every_instant():
    """The default plan (zigzag_30), its locked body: at every knot and every touchdown instant, the box
    vertex with the smallest closed-form strong margin (`models.contact_modes.strong_margin`) is strong by
    the LP enumeration and holds in MuJoCo. A deterministic sample (one vertex of four, 24 of the 96 cases,
    ~2 s); the slow test below runs the other three vertices, so the two together cover every case."""
    cases = _zigzag_cases(worst=True)
    assert len(cases) == 24          # 22 knots + 2 touchdown instants
    _check_strong_and_holds(cases)


@pytest.mark.slow
def test_zigzag_plan_other_vertices_strong_and_hold_at_every_instant():
    """The rest of the default plan's (instant, box vertex) cases: the three vertices per knot and touchdown
    instant that the test above leaves out (72 cases, ~6 s): strong by the LP enumeration, MuJoCo holds."""
    cases = _zigzag_cases(worst=False)
    assert len(cases) == 72
    _check_strong_and_holds(cases)


def test_stairs_weak_plan_tips_where_the_strong_margin_is_most_negative():
    """The weak stairs plan (stability.equilibrium = "weak"): among every (knot or touchdown instant, box
    vertex), the one with the most negative closed-form strong margin whose LP enumeration says weak but
    not strong. Chosen by that rule alone, before simulating (no fallback was needed: it moves). It is the
    touchdown instant that ends the last swing (phase 6; leg 2 arrives, legs 0 and 1 carry), vertex p = +0.05,
    q = -0.02, margin -0.0079: leg 0's riser pad separates and the body pivots clockwise about leg 1's
    sticking tread pad (mode (separate, stick)).

    MuJoCo moves it: the COM passes `MOVE` (5 mm) after ~0.17 s, as the closed-form pivot acceleration
    |a| ~ 0.36 m/s^2 predicts (t = sqrt(2 MOVE / |a|)); the COM moves along that acceleration and the body
    turns its way; the separating pad has lifted off its plane (~1 mm) while the sticking one stays on it
    without sliding along it.

    (Cases with margin ~ -1e-4 accelerate at ~6e-3 m/s^2 and need ~1.3 s to pass 5 mm, beyond `DURATION`:
    they creep 3 mm in 0.8 s, undecided, which is why the most negative margin is the test's criterion.)
    """
    scenario, instants = _instants("stairs")
    assert scenario.stability.equilibrium == "weak"
    ranked = sorted(((strong_margin(contacts, com, wrench, rho).margin, label, contacts, legs, com, rho, wrench)
                     for label, contacts, legs, com, rho in instants for wrench in scenario.disturbance.vertices()),
                    key=lambda case: case[0])
    for margin, label, contacts, legs, com, rho, wrench in ranked:
        result = strong_equilibrium(contacts, com, wrench, radius_of_gyration=rho)
        if result.weak and not result.strong:
            break
    else:
        pytest.fail("no weak-only (instant, box vertex) in the stairs plan")
    assert margin < 0.0
    closed = strong_margin(contacts, com, wrench, rho)
    run = simulate(contacts, com, wrench, radius_of_gyration=rho)
    mode = dict(zip((f"leg {leg}" for leg in legs), closed.mode))
    where = (f"{label}, p = {wrench.force[0]:g}, q = {wrench.torque:g}, rho = {rho:.4g} m: strong margin "
             f"{margin:.4g}, mode {mode} (LP modes {result.mode_names}), closed-form acceleration "
             f"({', '.join(f'{a:.3g}' for a in closed.acceleration)}); MuJoCo {run}, final (x, y, theta) "
             f"({', '.join(f'{v:.3g}' for v in run.final)})")
    assert closed.mode in result.mode_names, where
    assert run.moves, where
    ax, ay, alpha = closed.acceleration
    dx, dy, theta = run.final
    # the COM moves along the mode's acceleration, the body turns its way, at its rate
    assert (dx * ax + dy * ay) > 0.95 * math.hypot(dx, dy) * math.hypot(ax, ay), where
    assert theta * alpha > 0.0, where
    predicted = math.sqrt(2.0 * MOVE / math.hypot(ax, ay))
    assert 0.8 < run.time / predicted < 1.25, (where, f"predicted time to {MOVE} m: {predicted:.3g} s")
    # the separating pad lifts off its plane; the sticking one stays on it and does not slide along it (its
    # sphere centre moves tangentially only by rolling, RADIUS * |theta|): a pivot, not a slide
    lift = max(gap for gap, kind in zip(run.gaps, closed.mode) if kind == "separate")
    assert lift > 5e-4, where
    for c, gap, kind in zip(contacts, run.gaps, closed.mode):
        if kind == "stick":
            assert abs(gap) < 1e-4, where
            centre = np.array(c.point) + RADIUS * np.array(c.normal) - np.array(com)
            moved = np.array([dx, dy]) + theta * np.array([-centre[1], centre[0]])
            slip = abs(moved @ np.array(c.tangent))
            assert slip < 0.05 * lift + RADIUS * abs(theta) + 1e-5, (where, f"sticking pad slips {slip:.3g} m")
    print(f"\nstairs weak plan, most negative strong margin: {where}")
