"""The default rerun blueprint of a climb recording: the world with gravity down, plots, the phase text.

`viz.entities.WORLD` carries a static transform that flips y, because rerun's 2D views put y
downward; the view's visual bounds are therefore given in the flipped frame (y negated).
"""

import rerun.blueprint as rrb

from . import entities as E

WORLD_ROW_SHARES = [3, 2]         # the spatial view's height against the phase text's and plots' below it
LEGEND_CORNER = "LeftTop"         # where every plot puts its legend; `viz.recording.series_ranges` leaves it room


def view_ranges(bounds):
    """(x_range, y_range) of the spatial view for world ``bounds`` (y negated by the world flip)."""
    return [bounds.xmin, bounds.xmax], [-bounds.ymax, -bounds.ymin]


def plot_view(name, origin, ranges, contents=None, corner=LEGEND_CORNER):
    """A time-series view of ``origin`` (or ``contents``), its y range from ``ranges`` when given there."""
    span = (ranges or {}).get(origin)
    axis = {} if span is None else {"axis_y": rrb.ScalarAxis(range=span)}
    return rrb.TimeSeriesView(name=name, origin=origin, contents=contents or "$origin/**",
                              plot_legend=rrb.PlotLegend(corner=corner, visible=True), **axis)


def _ipopt_panel():
    """The Ipopt tab: a note that its data is on `ipopt_iter`, the objective and the log infeasibilities apart.

    Their legends go where an Ipopt run leaves room: the objective falls (top right), the infeasibilities
    fall from about 1 (bottom left)."""
    return rrb.Vertical(rrb.TextDocumentView(name="Ipopt: on the ipopt_iter timeline", origin=E.IPOPT_NOTE),
                        plot_view("Ipopt objective", E.SOLVE_OBJECTIVE, None, corner="RightTop"),
                        plot_view("Ipopt log10 infeasibility", E.SOLVE_INFEASIBILITY, None, corner="LeftBottom"),
                        row_shares=[1, 3, 3], name="Ipopt")


def default_blueprint(frame, live=False, planned=True, timed=False, ranges=None, first=()):
    """The blueprint: the spatial view across the top (climbs are wider than tall); the phase text and the plots
    under it; the time panel collapsed to its controls.

    ``frame`` is the world box the spatial view shows (the regions' box and the colour key above it);
    ``ranges`` ({plot origin: (lo, hi)}) the y ranges of the per-knot plots. A plan opens paused at its
    first knot with the weight-relative margins (robust equilibrium and its kin) on show. ``live`` adds
    the Ipopt tab; while the solve runs (``planned=False``) it comes first and is shown, the `ipopt_iter`
    timeline is active and the view follows the newest iterate. ``timed`` (a plan with a trajectory) puts
    the inertial p(t) and q(t) plots first and makes the `time` timeline active, so pressing play runs the
    climb at real speed; `knot` stays one click away in the timeline menu. ``first``: views put before every
    other tab, the first of them shown (a simulation's verdict and plots, `planner.sim.recording`).
    """
    x_range, y_range = view_ranges(frame)
    world = rrb.Spatial2DView(name="climb (gravity down)", origin="/", contents=[f"{E.WORLD}/**"],
                              visual_bounds=rrb.VisualBounds2D(x_range=x_range, y_range=y_range))
    margins = plot_view("margins [-]", E.MARGINS_EQUILIBRIUM, ranges)
    plots = [margins, plot_view("margins [m]", E.MARGINS_GEOMETRY, ranges),
             plot_view("liftoff curvature", E.CURVATURE, ranges),
             plot_view("lambdas", E.LAMBDAS, ranges),
             plot_view("predicted sliding", E.SLIDING, ranges)]
    shown = margins
    if live:
        ipopt = _ipopt_panel()
        plots.insert(2 if planned else 0, ipopt)
        shown = margins if planned else ipopt
    if timed:
        plots[:0] = [plot_view("inertial p(t) [-]", E.INERTIAL_P, ranges), plot_view("inertial q(t) [m]", E.INERTIAL_Q, ranges)]
    if first:
        plots[:0] = first
        shown = first[0]
    timeline = E.IPOPT_TIMELINE if not planned else E.TIME_TIMELINE if timed else E.KNOT_TIMELINE
    below = rrb.Horizontal(
        rrb.TextDocumentView(name="phase", origin=E.PHASE),
        rrb.Tabs(*plots, rrb.BarChartView(name="cost terms (weighted)", origin=E.COST,
                                          plot_legend=rrb.PlotLegend(corner="RightTop", visible=True)),
                 rrb.TextDocumentView(name="summary and colour key", origin=E.SUMMARY),
                 active_tab=plots.index(shown)),
        column_shares=[2, 3])
    return rrb.Blueprint(
        rrb.Vertical(world, below, row_shares=WORLD_ROW_SHARES),
        rrb.TimePanel(state="collapsed", timeline=timeline, play_state="paused" if planned else "following"),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
        collapse_panels=False)
