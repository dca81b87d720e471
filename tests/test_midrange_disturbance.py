"""sim.scenario_disturbances.MidrangeDisturbance: w = w_m^k + Delta w, with the onset ramp."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ismpc_edu.core.disturbances import RandomClassDisturbance, check_membership
from ismpc_edu.sim.scenario_disturbances import MidrangeDisturbance


def _push(d: MidrangeDisturbance, t: float) -> np.ndarray:
    """The constant part as an array on both axes, from the docstring: 0 before
    ``start``; with a ramp, ``sign(w_m) min(|w_m|, (k + 1) Delta^max)`` in interval k."""
    w = np.zeros(2)
    if t >= d.start:
        if d.onset == "ramp" and d.delta_max > 0:
            k = math.floor((t - d.start) / d.delta + 1e-9)
            w[d.axis] = math.copysign(min(abs(d.w_m), (k + 1) * d.delta_max), d.w_m)
        else:
            w[d.axis] = d.w_m
    return w


CASES = [
    dict(w_m=0.3, delta_max=0.02, axis=1, varying=True, midrange_bound=0.5),
    dict(w_m=-0.71, delta_max=0.08, axis=0, worst_case=True),
    dict(w_m=0.5, delta_max=0.0, axis=1),
    dict(w_m=0.4, delta_max=0.1, axis=1, onset="step", varying=True, worst_case=True),
    dict(w_m=0.0, delta_max=0.05, axis=1, varying=True),
]


@pytest.mark.parametrize("kw", CASES)
def test_value_and_midrange_are_push_plus_member(kw):
    """Bit for bit the push array plus the class member's value / mid-range (what the
    closed loops recorded before the push was added on its axis only)."""
    d = MidrangeDisturbance(delta=0.05, start=1.0, seed=3, duration=4.0, **kw)
    member = RandomClassDisturbance(
        delta_max=d.delta_max, delta=d.delta, duration=d.duration, seed=d.seed,
        step_fraction=1.0 if d.varying else 0.0, hold=d.hold, start=d.member_start,
        worst_case=d.worst_case, axes=(d.axis,), midrange_bound=d.midrange_bound)
    for t in np.arange(0.0, 4.5, 0.01):
        expect_w = _push(d, t) + member.value(t)
        expect_m = _push(d, t) + member.midrange(t)
        got_w, got_m = d.value(t), d.midrange(t)
        assert np.array_equal(got_w, expect_w) and np.array_equal(got_m, expect_m), t
        assert got_w[1 - d.axis] == 0.0 and got_m[1 - d.axis] == 0.0
    assert d.value(0.5)[d.axis] == 0.0  # before start
    # the ramp is complete by t = 3.9 s: the whole w_m is on
    assert d.midrange_at(3.9)[d.axis] == d.w_m + member.midrange(3.9)[d.axis]


def test_ramped_push_stays_in_the_class():
    """With the ramp, every jump of the mid-range is at most Delta^max (12) and w stays
    within Delta^max of it (11), also while w_m ramps up."""
    d = MidrangeDisturbance(w_m=0.6, delta_max=0.08, delta=0.05, axis=1, start=1.0,
                            varying=True, seed=1, duration=4.0)
    assert d.ramp_intervals == 7  # ceil(0.6 / 0.08) - 1
    t = np.arange(0.0, 4.0, 0.005)
    w = np.array([d.value(x)[1] for x in t])
    wm = np.array([d.midrange(x)[1] for x in t])
    assert check_membership(t, w, d.delta_max, d.delta, w_m=wm).member
    step = MidrangeDisturbance(w_m=0.6, delta_max=0.08, delta=0.05, axis=1, start=1.0,
                               onset="step", seed=1, duration=4.0)
    ws = np.array([step.value(x)[1] for x in t])
    wms = np.array([step.midrange(x)[1] for x in t])
    assert not check_membership(t, ws, step.delta_max, step.delta, w_m=wms).member
