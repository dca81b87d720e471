"""Closed loops on the LIP and what they produce.

``simulate`` (:func:`simulate_lip`, :func:`run_scenario`, the loop at 100 Hz), ``fast_step``
(the latency-tuned :meth:`ISMPC.step <ismpc_edu.core.ismpc.ISMPC.step>` the loop uses),
``result`` (:class:`SimulationResult`: series, events, metrics, ``.plot()``, export),
``scenarios`` (push, ramps, random), ``scenario_disturbances`` (the push, the ramps,
known mid-range members), ``state_observer`` (the DART loop's observer), ``reference_qp``
(the cvxpy cross-check), ``overrides`` (``--set`` names and the paper's
symbols), ``plots`` (the figures), ``tables`` (plain HTML tables), ``safe_files`` (output
files checked before the work, written atomically, kept in a fallback when a write fails).
"""

# registers the "cvxpy" reference QP backend (cvxpy itself is imported when one is built)
from ismpc_edu.sim import reference_qp as _reference_qp  # noqa: F401
