"""The fixed entity tree of every climb recording (later tools rely on these paths)."""

WORLD = "world"                               # static transform: flips y so gravity points down the screen
TERRAIN = "world/terrain"                     # static polyline, one strip per segment, coloured by friction
GROUND = "world/ground"                       # static: the solid ground under the terrain, an opaque picture that
#                                               hides the regions' parts below the surface (no COM goes there)
FRAME = "world/frame"                         # static: the box the regions are clipped to, drawn (they close on it)
BASE = "world/robot/base"
BASE_PATH = "world/robot/base/path"           # the base path up to the current knot (straight lines between knots)
LEGS = "world/robot/legs"                     # base-to-pad lines
PADS = "world/robot/pads"
COM = "world/robot/com"
COM_PATH = "world/robot/com/path"             # the COM path up to the current knot
SWING_PATH = "world/robot/swing_path"         # the current swing's pad path, liftoff foothold -> air knots ->
#                                               touchdown foothold; at the knots of the swing and its touchdown
CONES = "world/contacts/cones"                # friction-cone edges at each supporting contact
FORCES = "world/contacts/forces"              # contact forces holding the nominal wrench (arrows)
ROBUST = "world/regions/robust"               # robust polygon of the current stance (Or & Rimon Thm. 2)
STRIP = "world/regions/strip"                 # nominal frictional strip (Thm. 1), clipped to the view
STABLE = "world/regions/stable"               # three-leg strip or two-leg stable half-line (Rimon et al. Sec. V)
SLIDING_CONE = "world/regions/sliding_cone"   # bounded-sliding cone during swings (Lemma 6.2)
FILL = "fill"                                 # child of each region: its transparent fill (a picture, viz/raster.py)
ITERATE = "world/solve"                       # the current Ipopt iterate's geometry (live solves)
LEGEND = "world/legend"                       # static colour key right of the frame: a marker per kind of drawing,
LEGEND_LABELS = "world/legend/labels"         #   its name in dark text under it,
FRICTION_KEY = "world/legend/friction"        #   and the terrain's friction colour bar (the terrain's own mu marked),
FRICTION_TICKS = "world/legend/friction/ticks"   # its mu values in dark text
SIM = "world/sim"                             # climb simulate, on `time` only: the simulated robot over the plan's
SIM_BASE = "world/sim/base"                   #   its base,
SIM_LEGS = "world/sim/legs"                   #   legs (base to ankle),
SIM_SOLES = "world/sim/soles"                 #   soles (their arcs, as posed),
SIM_FORCES = "world/sim/forces"               #   and the terrain's force on each sole (arrows)

PLOTS = "plots"
MARGINS = "plots/margins"                     # per-knot margins, one series per name, but the curvature one:
MARGINS_EQUILIBRIUM = "plots/margins/equilibrium"   # the weight-relative ones [-] (forces, multipliers)
MARGINS_GEOMETRY = "plots/margins/geometry"   # the lengths [m] (sliding room, footprint, reach, clearances)
CURVATURE = "plots/curvature"                 # liftoff knots: the value kappa_G and the liftoff-curvature margin
KAPPA_G = "plots/curvature/kappa_G"           #   (child named after the margin), apart: kappa_G is about 2 m
LAMBDAS = "plots/lambdas"                     # frictionless multipliers, one series per leg
SLIDING = "plots/sliding"                     # predicted sliding per knot
COST = "plots/cost"                           # weighted cost terms, one single-bar chart per term (child: its name)
SOLVE = "plots/solve"                         # live solves, on `ipopt_iter` only:
SOLVE_OBJECTIVE = "plots/solve/objective"     #   the objective per iterate
SOLVE_INFEASIBILITY = "plots/solve/log10_infeasibility"   # log10 primal (children primal, ipopt_primal) and dual
#                                               (child dual) infeasibility per iterate
INERTIAL = "plots/inertial"                   # timed plans, on `time` only: the trajectory's inertial wrench
INERTIAL_P = "plots/inertial/p"               # p(t) [-] and q(t) [m] of the samples (child INERTIAL_VALUE), the
INERTIAL_Q = "plots/inertial/q"               #   disturbance box as constant lines (INERTIAL_BOX children) and, when
#                                               the box has an external part, the inertial budget, box minus
#                                               external (INERTIAL_BUDGET children, only then)
SIM_PLOTS = "plots/sim"                       # climb simulate, on `time`: the measured series (children base_error,
#                                               angle, and per leg slip, travel, gap, normal_force; servo forces
#                                               under SIM_SERVOS), each with its threshold as a constant line
SIM_SERVOS = "plots/sim/servos"
INERTIAL_VALUE = "value"
INERTIAL_BOX = ("box_lo", "box_hi")
INERTIAL_BUDGET = ("budget_lo", "budget_hi")

PHASE = "info/phase"                          # text describing the phase of the current knot
SUMMARY = "info/summary"                      # static plan summary (status, cost terms, solver, colour key)
IPOPT_NOTE = "info/ipopt"                     # live solves: static note that the Ipopt plots are on `ipopt_iter`
SIM_TEXT = "info/simulation"                  # climb simulate: static text of the verdict and the summary

KNOT_TIMELINE = "knot"
TIME_TIMELINE = "time"                        # [s] of a timed plan: BASE, LEGS, PADS and COM at every trajectory
#                                               sample, the INERTIAL series, every other per-knot entity at its
#                                               knot's instant
IPOPT_TIMELINE = "ipopt_iter"
