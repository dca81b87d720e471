"""ismpc_edu: robust IS-MPC gait generation with a restricted ZMP constraint, for teaching.

The method of "ZMP Constraint Restriction for Robust Gait Generation in Humanoids" (IS-MPC
with a robust stability constraint and a restricted ZMP constraint), as a small library
with notebooks, a LIP and a DART/NAO plant, dashboards and MeshCat views.

Layers (each imports only the layers above it in this list; ``tests/test_layers.py``):

===============  ==========================================================================
``core``         the paper's math: parameters and presets, the LIP (1)-(4), footsteps and
                 the ZMP box (5), restriction functions (19), the feasibility region (21)
                 and the bounds of Props. 1-2 (22)-(23), the QP (15)-(18), the IS-MPC
                 controller, the disturbance class (11)-(12), the observer, QP solvers.
                 Needs numpy, scipy, daqp only (matplotlib for ``.plot()``).
``sim``          the LIP closed loop, its result object (``.plot()``), scenarios and their
                 disturbances, ``--set``, the cvxpy reference QP ([reference] extra)
``dart``         the NAO in DART: model, world, walker, sensing, closed loop ([dart] extra)
``studies``      adversaries and the adversarial study of Props. 1-2, the paper check,
                 the experiments of the notebooks
``sweep``        Dask sweeps to Parquet tables ([sweep] extra)
``viz``          MeshCat scenes and recordings, the live figure ([lab] extra)
``widgets``      the notebooks' ipywidgets dashboards ([lab] extra)
``course``       exercise checkers, nbgrader assignment, course map, static site
``bench``        every benchmark and the browser session
``cli``          ``ismpc-edu`` (argparse and ``--set`` parsing)
===============  ==========================================================================

Example::

    from ismpc_edu import RobustParams, preset, run_scenario

    result = run_scenario("push", "robust", preset("paper"), RobustParams(delta_max=0.08))
    print(result.summary())
    result.plot()
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from ismpc_edu.core.disturbances import Disturbance, RandomClassDisturbance, check_membership
from ismpc_edu.core.exceptions import MissingExtraError, ParameterError
from ismpc_edu.core.feasibility import (
    FeasibilityRegion,
    feasibility_region,
    gamma_max,
    linear_restriction_from_proposition,
    mu_max,
    restriction_slope_bounds,
)
from ismpc_edu.core.footsteps import Footstep, FootstepPlan
from ismpc_edu.core.ismpc import ISMPC, InfeasibilityEvent, StepOutput
from ismpc_edu.core.lip import DiscreteLIP, divergent_component, natural_frequency
from ismpc_edu.core.observer import DisturbanceObserver
from ismpc_edu.core.params import PRESETS, GaitParams, RobustParams, preset
from ismpc_edu.core.restriction import (
    ExponentialRestriction,
    LinearRestriction,
    NoRestriction,
    Restriction,
    SaturatedLinearRestriction,
    make_restriction,
)
from ismpc_edu.sim.result import SimulationResult
from ismpc_edu.sim.scenario_disturbances import ConstantPush, MidrangeDisturbance, RampTerrain
from ismpc_edu.sim.scenarios import make_scenario
from ismpc_edu.sim.simulate import LoopOptions, run_scenario, simulate_lip
from ismpc_edu.sim.state_observer import StateObserver

try:
    __version__ = version("ismpc_edu")
except PackageNotFoundError:  # a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "ISMPC",
    "PRESETS",
    "ConstantPush",
    "DiscreteLIP",
    "Disturbance",
    "DisturbanceObserver",
    "ExponentialRestriction",
    "FeasibilityRegion",
    "Footstep",
    "FootstepPlan",
    "GaitParams",
    "InfeasibilityEvent",
    "LinearRestriction",
    "LoopOptions",
    "MidrangeDisturbance",
    "MissingExtraError",
    "NoRestriction",
    "ParameterError",
    "RampTerrain",
    "RandomClassDisturbance",
    "Restriction",
    "RobustParams",
    "SaturatedLinearRestriction",
    "SimulationResult",
    "StateObserver",
    "StepOutput",
    "__version__",
    "check_membership",
    "divergent_component",
    "feasibility_region",
    "gamma_max",
    "linear_restriction_from_proposition",
    "make_restriction",
    "make_scenario",
    "mu_max",
    "natural_frequency",
    "preset",
    "restriction_slope_bounds",
    "run_scenario",
    "simulate_lip",
]
