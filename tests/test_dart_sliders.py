"""The DART NAO under the sliders (notebooks 07-08) and pushed live (DartLive).

Real DART runs (short), no mocks: a slider change re-runs the robust controller with the
new values, the nominal run comes from the cache unless w_m changes, the Props. 1-2 status
follows the sliders at once, and a push from the live view moves the robot's lateral CoM
against an unpushed twin.
"""

from __future__ import annotations

import asyncio
import re
import threading

import numpy as np
import pytest

from ismpc_edu.core.exceptions import ParameterError
from ismpc_edu.core.feasibility import restriction_slope_bounds

pytestmark = pytest.mark.dart


def _text(html: str) -> str:
    return re.sub(r"<[^>]+>", " ", html)


def _run_in_loop(coro) -> None:
    """``asyncio.run`` in a thread of its own (this thread may already run a loop, e.g.
    playwright's for the browser tests of the same session)."""
    errors: list[BaseException] = []

    def target() -> None:
        try:
            asyncio.run(coro)
        except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
            errors.append(exc)

    t = threading.Thread(target=target)
    t.start()
    t.join(timeout=120)
    assert not t.is_alive(), "the event loop did not finish"
    if errors:
        raise errors[0]


@pytest.fixture(scope="module")
def push_dash():
    from ismpc_edu.widgets.dart_dashboard import DartComparison

    d = DartComparison("push", duration=2.0, show_3d=False)
    d.run()
    return d


def test_sliders_name_the_symbols(push_dash):
    d = push_dash
    assert d.delta_max.description.startswith("Δmax")
    assert d.r.description.startswith("r ")
    # the paper's names: w is the push, w_m the controller's mid-range (here the observer's
    # estimate, plot (b))
    assert d.w_m is not None and d.w_m.description.startswith("w (push)")
    assert not d.delta_max.continuous_update and not d.r.continuous_update  # on release


def test_r_slider_reruns_only_the_robust_robot_with_the_new_value(push_dash):
    d = push_dash
    nominal_before = d.last.results["nominal"]
    robust_before = d.last.results["robust"]
    d.r.value = 0.012  # no running event loop here: the re-run happens at once
    s = d.last
    assert s.rerun == ("robust",)
    assert s.results["nominal"] is nominal_before  # cached: Δmax/r do not change it
    assert s.results["robust"] is not robust_before
    assert s.results["robust"].extra["r"] == pytest.approx(0.012)
    assert s.results["robust"].extra["delta_max"] == pytest.approx(d.delta_max.value)
    assert d.progress.value == d.progress.max
    # the plot shows the new robust run
    np.testing.assert_allclose(d.lines["robust"]["com"].get_ydata(), s.results["robust"].com[:, 1])
    assert "r = 0.012" in _text(d.status.value)


def test_delta_max_with_r_fixed_says_why_nothing_changes(push_dash):
    """Delta^max enters the QP only through r: with r fixed a new Delta^max re-runs
    nothing (the same runs) and the status says so; with r = r_min(Delta^max) ticked, r
    follows Delta^max (slider disabled) and the robust robot is re-run."""
    d = push_dash
    d.r.value = 0.03
    robust_before = d.last.results["robust"]
    d.delta_max.value = 0.12
    assert d.last.results["robust"] is robust_before and d.last.rerun == ()
    assert "r is fixed" in _text(d.bounds.value)
    d.r_auto.value = True
    try:
        b = restriction_slope_bounds(d.gait, 0.12, d.proposition, d.v_max)
        assert d.r.disabled and d.r.value == pytest.approx(round(b.r_min, 3))
        d.delta_max.value = 0.04
        b = restriction_slope_bounds(d.gait, 0.04, d.proposition, d.v_max)
        assert d.r.value == pytest.approx(round(b.r_min, 3))
        assert d.last.results["robust"].extra["r"] == pytest.approx(d.r.value)
        assert "r follows Δmax" in _text(d.bounds.value)
    finally:
        d.r_auto.value = False
    assert not d.r.disabled


def test_restriction_kind_is_applied(push_dash):
    d = push_dash
    d.kind.value = "saturated"
    assert d.last.results["robust"].extra["restriction"] == "SaturatedLinearRestriction"
    assert "Eq. 24" in _text(d.bounds.value)
    d.kind.value = "linear"
    assert d.last.results["robust"].extra["restriction"] == "LinearRestriction"


def test_w_m_slider_changes_the_push_of_both_robots(push_dash):
    d = push_dash
    d.w_m.value = 0.4
    s = d.last
    assert set(s.rerun) == {"nominal", "robust"}
    for res in s.results.values():
        assert res.extra["push_force_n"] == pytest.approx(0.4 * res.extra["total_mass_kg"],
                                                          rel=1e-9)


def test_bound_status_follows_the_sliders_without_a_run(push_dash):
    d = push_dash
    d.auto.value = False
    started = d.runs_started
    try:
        d.r.value = 0.02
        d.delta_max.value = 0.02
        assert d.runs_started == started  # no DART run: only the status changed
        text = _text(d.bounds.value)
        b1 = restriction_slope_bounds(d.gait, 0.02, 1, d.v_max)
        assert f"{b1.r_min:.4f}" in text
        ok = b1.r_min <= 0.02 <= b1.r_max
        assert ("guaranteed :  yes" in text) == ok
        d.r.value = 0.1  # above d / (2 T_c): Eq. (20) fails and the box empties
        assert "box empty after" in _text(d.bounds.value)
        assert "press the button" in d.state.value
    finally:
        d.auto.value = True


def test_newer_slider_value_supersedes_a_run_in_progress():
    """In a kernel the re-run is an asyncio task; a newer value cancels the older run and
    only the latest is simulated to the end."""
    from ismpc_edu.widgets.dart_dashboard import DartComparison

    d = DartComparison("ramps", duration=1.5, show_3d=False)
    d.background = True  # what a kernel does (here: a plain asyncio loop)

    async def drive():
        d.r.value = 0.01
        await asyncio.sleep(0.05)
        d.r.value = 0.02
        while d._task is not None and not d._task.done():
            await asyncio.sleep(0.02)

    _run_in_loop(drive())
    assert d.runs_superseded >= 1
    assert d.last.params["r"] == pytest.approx(0.02)
    assert d.last.results["robust"].extra["r"] == pytest.approx(0.02)


# ------------------------------------------------------------------------ live
def test_push_moves_the_lateral_com_against_an_unpushed_twin():
    """DART is deterministic (seeded sensor noise): the same walk without the push is the
    reference. Measured (8 N for 0.3 s at t = 1.5 s): the nominal CoM goes 20-90 mm to
    the left within 0.4 s and the robot falls; the robust one first moves a few mm to the
    left, then its admittance to the observer's estimate brings it back."""
    from ismpc_edu.widgets.dart_live import DartLive

    pushed, twin = DartLive("both"), DartLive("both")
    for d in (pushed, twin):
        d.walk_for(1.5)
    pushed.push("left", 8.0, 0.3)
    dy = {"nominal": [], "robust": []}
    for _ in range(4):
        for d in (pushed, twin):
            d.walk_for(0.1)
        for k in dy:
            dy[k].append(pushed.lateral_com()[k] - twin.lateral_com()[k])
    assert dy["nominal"][-1] > 0.01, f"nominal: {np.round(np.array(dy['nominal']) * 1e3, 1)} mm"
    assert max(dy["robust"][:3]) > 0.0005, f"robust: {np.round(np.array(dy['robust']) * 1e3, 1)}"
    assert sum(e.kind == "push" for e in pushed.stats.events) == 2  # both robots pushed
    # the 3D view got both robots and frames over the widget's connection
    assert set(pushed.scene.robots) == {"nominal", "robust"}
    assert pushed.stats.frames > 0 and pushed.scene.widget.throttle.commands_in > 100
    assert "lateral CoM y" in _text(pushed.status.value)


def test_a_fall_is_an_event_and_stops_that_robot():
    from ismpc_edu.widgets.dart_live import DartLive

    d = DartLive("nominal")
    d.walk_for(1.5)
    d.push("right", 40.0, 1.0)
    d.walk_for(2.5)
    falls = [e for e in d.stats.events if e.kind == "fall"]
    assert falls and "FELL" in falls[0].text
    assert d.done and d.loops["nominal"].fell
    assert "FELL" in d.events_html.value and "FELL" in d.status.value
    x = d.lines["nominal"]["fall"].get_xdata()[0]
    assert -5.0 <= x <= 0.0  # the fall is marked on the scrolling plot


def test_live_walk_runs_as_a_task_and_stops():
    from ismpc_edu.widgets.dart_live import DartLive

    d = DartLive("robust", speed=1.0)
    d.background = True

    async def drive():
        d.start()
        await asyncio.sleep(0.8)
        d.push("forward")
        await asyncio.sleep(0.4)
        d.stop()
        await asyncio.sleep(0.05)

    _run_in_loop(drive())
    assert d.stats.ticks > 0
    assert d._task.done() and not d._running
    # paced: never faster than asked (it may be slower on a loaded machine)
    assert d.stats.realtime_factor <= 1.0 * 1.05 + 0.05
    assert "stopped" in _text(d.status.value)


def test_no_background_run_outside_a_kernel_even_with_a_running_loop():
    """A running loop that is not a Jupyter kernel's (playwright's, asyncio.run's) must
    not get the DART run: nobody may drive it, so the run happens at once."""
    from ismpc_edu.widgets.dart_dashboard import running_loop

    seen = []

    async def probe():
        seen.append((running_loop(), running_loop(True) is not None, running_loop(False)))

    _run_in_loop(probe())
    assert seen == [(None, True, None)]


def test_bad_push_direction_and_mode_are_parameter_errors():
    from ismpc_edu.widgets.dart_live import DartLive

    with pytest.raises(ParameterError, match="mode must be one of"):
        DartLive("sideways")
    d = DartLive("robust")
    with pytest.raises(ParameterError, match="direction must be one of"):
        d.push("up")
