"""The default rerun blueprint of a climb recording: the world with gravity down, plots, the phase text.

`viz.entities.WORLD` carries a static transform that flips y, because rerun's 2D views put y
downward; the view's visual bounds are therefore given in the flipped frame (y negated).
"""

import rerun.blueprint as rrb

from . import entities as E


def view_ranges(bounds):
    """(x_range, y_range) of the spatial view for world ``bounds`` (y negated by the world flip)."""
    return [bounds.xmin, bounds.xmax], [-bounds.ymax, -bounds.ymin]


def default_blueprint(bounds, live=False, planned=True, timed=False):
    """The blueprint: spatial view left; phase text and time series right; time panel expanded.

    ``live`` adds the Ipopt panel (objective and infeasibility per iterate); while the solve runs
    (``planned=False``) it comes first and the `ipopt_iter` timeline is active, then the `knot` one.
    ``timed`` (a plan with a trajectory) puts the inertial p(t) and q(t) plots first and makes the
    `time` timeline active, so pressing play runs the climb at real speed; `knot` stays one click away.
    """
    x_range, y_range = view_ranges(bounds)
    world = rrb.Spatial2DView(name="climb (gravity down)", origin="/", contents=[f"{E.WORLD}/**"],
                              visual_bounds=rrb.VisualBounds2D(x_range=x_range, y_range=y_range))
    plots = [rrb.TimeSeriesView(name="margins", origin=E.MARGINS),
             rrb.TimeSeriesView(name="lambdas, kappa_G", origin=E.PLOTS,
                                contents=[f"{E.LAMBDAS}/**", f"{E.KAPPA_G}/**"]),
             rrb.TimeSeriesView(name="predicted sliding", origin=E.SLIDING)]
    if live:
        plots.insert(1 if planned else 0, rrb.TimeSeriesView(name="Ipopt", origin=E.SOLVE))
    if timed:
        plots[:0] = [rrb.TimeSeriesView(name="inertial p(t) [-]", origin=E.INERTIAL_P),
                     rrb.TimeSeriesView(name="inertial q(t) [m]", origin=E.INERTIAL_Q)]
    timeline = E.IPOPT_TIMELINE if not planned else E.TIME_TIMELINE if timed else E.KNOT_TIMELINE
    side = rrb.Vertical(
        rrb.TextDocumentView(name="phase", origin=E.PHASE),
        rrb.Tabs(*plots, rrb.BarChartView(name="cost terms (weighted)", origin=E.COST),
                 rrb.TextDocumentView(name="summary", origin=E.SUMMARY)),
        row_shares=[1, 1])
    return rrb.Blueprint(
        rrb.Horizontal(world, side, column_shares=[3, 2]),
        rrb.TimePanel(state="expanded", timeline=timeline),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
        collapse_panels=False)
