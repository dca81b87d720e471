"""A LIP closed loop continued from a prefix (``simulate_lip(..., prefix=...)``) gives the
whole loop's numbers exactly, and refuses a prefix it cannot continue."""

from __future__ import annotations

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.footsteps import FootstepPlan
from ismpc_edu.core.ismpc import ISMPC
from ismpc_edu.core.params import RobustParams, preset
from ismpc_edu.core.qp import HorizonBuilder
from ismpc_edu.sim.result import SERIES
from ismpc_edu.sim.scenario_disturbances import ConstantPush
from ismpc_edu.sim.simulate import LoopOptions, loop_prefix, simulate_lip

GAIT = preset("paper")
PLAN = FootstepPlan.generate(GAIT)
ROBUST = RobustParams(delta_max=0.0, restriction="none")


def _assert_same(a, b) -> None:
    for k in (*SERIES, "t", "feasible"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    assert a.diverged_at == b.diverged_at
    assert [(e.t, e.axis, e.reason, e.relaxation) for e in a.events] == \
        [(e.t, e.axis, e.reason, e.relaxation) for e in b.events]


@pytest.mark.parametrize("source", ["oracle", "observer"])
@pytest.mark.parametrize("robust", [None, ROBUST], ids=["nominal", "robust"])
def test_continued_loops_equal_whole_loops(source, robust):
    """Pushes of several sizes from t = 2 s continue one prefix (t < 2 s); each equals
    the whole loop number for number (events included), also after other continuations
    and for a loop that diverges and stops after the push."""
    opts = LoopOptions(duration=4.0, midrange_source=source)
    hb = HorizonBuilder(GAIT, PLAN)
    prefix = loop_prefix(GAIT, ISMPC(GAIT, PLAN, robust, builder=hb),
                         ConstantPush(acceleration=0.0, start=2.0), 2.0, opts)
    assert prefix.ticks == 200
    stopped = 0
    for w in (0.71, 1.5, -0.4):
        push = ConstantPush(acceleration=w, start=2.0)
        whole = simulate_lip(GAIT, ISMPC(GAIT, PLAN, robust, builder=hb), push, opts)
        part = simulate_lip(GAIT, ISMPC(GAIT, PLAN, robust, builder=hb), push, opts,
                            prefix=prefix)
        _assert_same(part, whole)
        stopped += whole.t.size < 400
        assert prefix.ticks == 200  # the prefix is not changed by a continuation
    if robust is None:
        assert stopped > 0  # the nominal loop runs away under the larger pushes


def test_primed_controller_continues_without_replay():
    """A controller primed ahead of time (the replay done while a dashboard waits) gives
    the same loop; once used, or primed for another prefix, it is refused."""
    opts = LoopOptions(duration=3.0, midrange_source="oracle")
    quiet = ConstantPush(0.0, start=1.5)
    prefix = loop_prefix(GAIT, ISMPC(GAIT, PLAN, ROBUST), quiet, 1.5, opts)
    other = loop_prefix(GAIT, ISMPC(GAIT, PLAN, ROBUST), quiet, 1.0, opts)
    push = ConstantPush(acceleration=1.0, start=1.5)
    primed = prefix.prime(ISMPC(GAIT, PLAN, ROBUST))
    assert primed.solver_calls == len(prefix.solver_calls) > 0
    _assert_same(simulate_lip(GAIT, primed, push, opts, prefix=prefix),
                 simulate_lip(GAIT, ISMPC(GAIT, PLAN, ROBUST), push, opts))
    with pytest.raises(ParameterError, match="as built"):  # used up by that loop
        simulate_lip(GAIT, primed, push, opts, prefix=prefix)
    for_other = other.prime(ISMPC(GAIT, PLAN, ROBUST))
    with pytest.raises(ParameterError, match="as built"):
        simulate_lip(GAIT, for_other, push, opts, prefix=prefix)


def test_prefix_refuses_what_it_cannot_continue():
    opts = LoopOptions(duration=3.0, midrange_source="oracle")
    prefix = loop_prefix(GAIT, ISMPC(GAIT, PLAN, None), ConstantPush(0.0, start=1.0), 1.0,
                         opts)
    push = ConstantPush(acceleration=0.5, start=1.0)
    with pytest.raises(ParameterError, match="disturbance: differs .* t = 0.5 s"):
        simulate_lip(GAIT, ISMPC(GAIT, PLAN, None), ConstantPush(0.5, start=0.5), opts,
                     prefix=prefix)
    used = ISMPC(GAIT, PLAN, None)
    simulate_lip(GAIT, used, push, opts)
    with pytest.raises(ParameterError, match="controller: .* as built"):
        simulate_lip(GAIT, used, push, opts, prefix=prefix)
    with pytest.raises(ParameterError, match="another problem"):
        simulate_lip(GAIT, ISMPC(GAIT, PLAN, ROBUST), push, opts, prefix=prefix)
    with pytest.raises(ParameterError, match="LoopOptions"):
        simulate_lip(GAIT, ISMPC(GAIT, PLAN, None), push,
                     LoopOptions(duration=3.0, midrange_source="zero"), prefix=prefix)
    with pytest.raises(ParameterError, match="until"):
        loop_prefix(GAIT, ISMPC(GAIT, PLAN, None), push, 5.0, opts)


def test_disturbance_dashboard_runs_equal_whole_loops():
    """The notebook 03 dashboard continues its push runs from loops up to the push: what
    it shows equals whole loops, for several w_m and both mid-range sources."""
    from ismpc_edu.widgets.disturbance_dashboard import DisturbanceDashboard

    d = DisturbanceDashboard(duration=4.0)
    for source, w_m in (("oracle", 1.2), ("observer", 0.71), ("observer", -0.5),
                        ("oracle", 0.3)):
        with d.hold():
            d.source.value = source
            d.w_m.value = w_m
        push = ConstantPush(acceleration=w_m, start=d.push_start, axis=1)
        opts = LoopOptions(duration=4.0, midrange_source=source)
        _assert_same(d.last.nominal, simulate_lip(GAIT, ISMPC(GAIT, PLAN, None), push, opts))
        _assert_same(d.last.robust, simulate_lip(GAIT, ISMPC(GAIT, PLAN, ROBUST), push, opts))
    assert set(d._prefixes) == {"oracle", "observer"}  # one pair of prefixes per source
