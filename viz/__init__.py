"""climb's views: matplotlib figures and rerun recordings, drawn from `models` results and plans.

The public names below are imported on first use (`models.lazy`): rerun and matplotlib
load only when a recording or a figure is made.
"""

from models.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".recording": ["write_rrd", "new_recording", "log_plan"],
    ".blueprint": ["default_blueprint"],
    ".plan_figure": ["draw_plan", "write_plan_figure"],
})
