"""No "Figure N" header above the course's pyplot figures in JupyterLab (ipympl)."""

from __future__ import annotations

import pytest


# ipympl's toolbar passes an argument traitlets no longer takes (third-party, not ours)
@pytest.mark.filterwarnings("ignore:Passing unrecognized arguments to super:DeprecationWarning")
def test_pyplot_figures_of_notebook_07_have_no_figure_header():
    """ipympl shows "Figure N" above a pyplot figure unless told (notebook 07's stray
    "Figure 2"): the figures the notebook makes hide it."""
    import matplotlib

    matplotlib.use("module://ipympl.backend_nbagg", force=True)
    try:
        import matplotlib.pyplot as plt

        from ismpc_edu.sim.plots import _new_figure
        from ismpc_edu.viz import paper_figures

        fig, _ = _new_figure(1, 1, (3, 3))
        assert fig.canvas.header_visible is False
        fig2, _ = paper_figures._panels(None, (4, 3))
        assert fig2.canvas.header_visible is False
        plt.close("all")
    finally:
        matplotlib.use("agg", force=True)
