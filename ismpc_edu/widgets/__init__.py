"""Notebook dashboards: ipywidgets controls + matplotlib figures updated in place.

The figures reach the browser as :class:`~ismpc_edu.viz.live_figure.LiveFigure` (static
part once as a PNG, moving lines as arrays; see :mod:`.base` for the other modes).

One module per notebook dashboard; each dashboard is a class with ``.widget`` (the
ipywidgets container to display), its controls as attributes, ``.update()`` (recompute
and redraw in place) and attributes holding what was computed last.

=====================================  ==============================================
module                                 notebook
=====================================  ==============================================
:mod:`.lip_dashboard`                  01 LIP and divergent component, Eqs. (1)-(3)
:mod:`.nominal_dashboard`              02 nominal IS-MPC, Eqs. (4)-(8)
:mod:`.disturbance_dashboard`          03 disturbance class (11)-(12), Eq. (15)
:mod:`.restriction_dashboard`          04 restriction, region (21), Props. 1-2
:mod:`.sweep_dashboard`                05 Props. 1-2 put to the test
:mod:`.dart_dashboard`                 07-08 NAO in DART (runs start from a button)
=====================================  ==============================================
"""

from ismpc_edu.core.exceptions import require_installed

require_installed(("ipywidgets", "anywidget"), "lab", "the dashboards (ismpc_edu.widgets)")

from ismpc_edu.widgets.dashboard import Dashboard, FigurePane, new_figure, using_ipympl  # noqa: E402 (after the extra's check)

__all__ = ["Dashboard", "FigurePane", "new_figure", "using_ipympl"]
