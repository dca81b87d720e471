"""The recorded MeshCat page's own render loop in a real browser (Debian chromium).

The page (``PAGE_TEMPLATE``) runs MeshCat's viewer without MeshCat's loop and renders
under a budget; these tests read the page's own record of its renders
(``window.meshcatBudget``): no wall-clock assertion, only how the renders relate to the
costs the page measured itself.
"""

from __future__ import annotations

import base64
import html
import re

import numpy as np
import umsgpack
from browser_support import MARKS

pytestmark = MARKS

ORIGIN = "http://ismpc-edu.test"
PARENT = ('<!DOCTYPE html><html><body style="margin:0"><div style="width:640px">{embed}</div>'
          '<input id="other" type="range"></body></html>')


def _serve(browser, body: str):
    page = browser.new_page(viewport={"width": 800, "height": 600})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.route(f"{ORIGIN}/**",
               lambda route: route.fulfill(status=200, body=body, content_type="text/html"))
    page.goto(f"{ORIGIN}/index.html")
    return page, errors


def _embedded(browser, page_html: str, height: int = 360):
    """``page_html`` inside an iframe srcdoc of another page, as notebooks show it."""
    from ismpc_edu.viz.meshcat_scene import iframe_srcdoc

    page, errors = _serve(browser, PARENT.format(embed=iframe_srcdoc(page_html, height)))
    page.wait_for_function("document.querySelector('iframe') !== null")
    frame = page.frames[1]
    frame.wait_for_function("window.meshcatReady === true", timeout=30_000)
    return page, frame, errors


def _walk_run(seconds: float = 2.0):
    """A recorded run of the test biped walking 0.2 m/s sideways (root joint's y)."""
    from test_meshcat_helpers import make_bot, set_pose

    from ismpc_edu.viz.recording import RunRecorder

    sk = make_bot()
    rec = RunRecorder(sk, "bot")
    for k in range(int(seconds * 50) + 1):
        t = k / 50
        set_pose(sk, t)
        q = sk.getPositions()
        q[4] = 0.2 * t
        sk.setPositions(q)
        rec.record(t, sk, com=sk.getCOM())
    return rec.finish()


def _budget(frame) -> dict:
    return frame.evaluate("() => ({times: meshcatBudget.times.slice(), "
                          "costs: meshcatBudget.costs.slice(), share: meshcatBudget.share, "
                          "renders: meshcatBudget.renders, frameMs: meshcatBudget.frameMs})")


def _wait_for_renders(page, frame, ms: float, renders: int) -> dict:
    """The page's record after ``ms`` of rendering, or later once it holds ``renders``
    renders with their cost measured: a loaded machine renders fewer per second, and the
    assertions read the page's own record, not the clock (at most 60 s more)."""
    page.wait_for_timeout(ms)
    for _ in range(120):
        b = _budget(frame)
        if len(_renders(b)[0]) >= renders:
            break
        page.wait_for_timeout(500)
    return b


def _renders(b: dict) -> tuple[np.ndarray, np.ndarray]:
    """Starts of the renders recorded since the reset and their costs (ms), each render
    followed by another (its cost measured)."""
    cost = dict(map(tuple, b["costs"]))
    starts = [t for t in b["times"] if t in cost]
    return np.array(starts), np.array([cost[t] for t in starts])


def test_slow_renders_are_spaced_to_the_budget_when_embedded(browser):
    from ismpc_edu.viz.meshcat_scene import EMBEDDED_RENDER_SHARE
    from ismpc_edu.viz.recording import animation_html

    page_html = animation_html([_walk_run()])  # loops: it renders all the time
    page, frame, errors = _embedded(browser, page_html)
    assert not errors, errors
    # every render made 80 ms slower (busy-waiting in the page's main thread)
    frame.evaluate("() => { meshcatBudget.slowMs = 80; meshcatBudget.times = [];"
                   " meshcatBudget.costs = []; }")
    b = _wait_for_renders(page, frame, 3500, 4)
    page.close()
    assert b["share"] == EMBEDDED_RENDER_SHARE
    times, costs = _renders(b)
    n = len(times) - 1
    assert n >= 3, b
    assert costs.min() >= 80.0  # each render's cost includes its slowness
    gaps = np.diff(times)[:n]
    s = b["share"]
    # after a render of cost c the next starts no sooner than c + (c - frame) (1 - s) / s
    want = costs[:n] + (costs[:n] - b["frameMs"]) * (1 - s) / s
    print(f"render costs p50 {np.median(costs):.0f} ms, gaps p50 {np.median(gaps):.0f} ms, "
          f"{len(times)} renders")
    assert np.all(gaps >= want - 1.0), (gaps, want)
    # the renders' share of the page's time (beyond one frame each) stays within budget
    assert (costs[:n] - b["frameMs"]).sum() / (times[n] - times[0]) <= s + 0.005


def test_a_page_of_its_own_is_not_spaced(browser):
    """No embedding page: no budget, every frame it gets is rendered (the same slowness)."""
    from ismpc_edu.viz.recording import animation_html

    page, errors = _serve(browser, animation_html([_walk_run()]))
    page.wait_for_function("window.meshcatReady === true", timeout=30_000)
    page.evaluate("() => { meshcatBudget.slowMs = 80; meshcatBudget.times = [];"
                  " meshcatBudget.costs = []; }")
    b = _wait_for_renders(page, page.main_frame, 1200, 4)
    page.close()
    assert not errors, errors
    assert b["share"] == 1.0
    times, costs = _renders(b)
    n = len(times) - 1
    assert n >= 3, b
    # each render starts in the frame right after the previous one's cost
    assert np.all(np.diff(times)[:n] <= costs[:n] + 3 * b["frameMs"])


def test_input_on_the_embedding_page_holds_the_renders(browser):
    from ismpc_edu.viz.meshcat_scene import INPUT_HOLD_MS
    from ismpc_edu.viz.recording import animation_html

    page, frame, errors = _embedded(browser, animation_html([_walk_run()]))
    page.wait_for_timeout(300)
    # keys pressed on a slider of the embedding page, one every 100 ms for 1.2 s
    page.focus("#other")
    before = _budget(frame)["renders"]
    page.keyboard.press("ArrowRight")
    # when the page saw the first key (the frame's clock)
    t0 = frame.evaluate("() => meshcatBudget.heldUntil - meshcatBudget.holdMs")
    for _ in range(11):
        page.wait_for_timeout(100)
        page.keyboard.press("ArrowRight")
    t1 = frame.evaluate("() => performance.now()")
    during = [t for t in _budget(frame)["times"] if t0 < t < t1]
    # the hold ends INPUT_HOLD_MS after the last key; then the replay renders again
    page.wait_for_timeout(INPUT_HOLD_MS + 500)
    after = _budget(frame)["renders"]
    for _ in range(120):  # a loaded machine may take longer to the next render
        if after > before:
            break
        page.wait_for_timeout(500)
        after = _budget(frame)["renders"]
    page.close()
    assert not errors, errors
    assert during == []            # nothing rendered while the student pressed keys
    assert after > before          # and the replay renders again afterwards


def _page_commands(embed: str) -> list[dict]:
    """The MeshCat commands packed into an ``iframe_srcdoc`` snippet's page."""
    doc = html.unescape(re.search(r'srcdoc="([^"]*)"', embed).group(1))
    packed = re.search(r"var commands = \[(.*?)\];", doc, re.S).group(1)
    return [umsgpack.unpackb(base64.b64decode(s)) for s in re.findall(r'"([^"]+)"', packed)]


def test_dart_dashboard_replays_once_then_idles_and_controls_still_work(browser):
    """Notebook 07's dashboard: its page plays the run once, then renders nothing while
    nothing changes; MeshCat's play and time scrubber still move the NAO."""
    from ismpc_edu.widgets.dart_dashboard import DartComparison

    dash = DartComparison("push", duration=1.0)
    dash.background = False
    dash.run()
    embed = dash.view3d.value
    anim = [c for c in _page_commands(embed) if c["type"] == "set_animation"]
    assert len(anim) == 1
    assert anim[0]["options"] == {"play": True, "repetitions": 1}

    page, frame, errors = _embedded(browser, html.unescape(
        re.search(r'srcdoc="([^"]*)"', embed).group(1)), height=440)
    duration = frame.evaluate("() => viewer.animator.duration")
    assert 0.9 < duration < 1.2
    frame.wait_for_function("() => viewer.animator.playing === false", timeout=30_000)
    page.wait_for_timeout(300)
    idle0 = _budget(frame)["renders"]
    page.wait_for_timeout(1000)
    idle1 = _budget(frame)["renders"]
    # a NAO link: its pose at two scrubber times (the time controller, as dragged)
    path = next(a["path"] for a in anim[0]["animations"] if "/overlays/" not in a["path"])
    parts = [p for p in path.split("/") if p]
    poses = []
    for when in (0.1, 0.9):
        poses.append(frame.evaluate(
            """([parts, when]) => { viewer.animator.time_scrubber.setValue(when);
                 const o = viewer.scene_tree.find(parts).object;
                 return [...o.position.toArray(), ...o.quaternion.toArray()]; }""",
            [parts, when]))
    # MeshCat's "play" button (dat.GUI) replays it: renders again
    frame.locator(".dg .property-name", has_text="play").first.click()
    frame.wait_for_function(f"() => meshcatBudget.renders > {idle1}", timeout=10_000)
    playing = frame.evaluate("() => viewer.animator.playing")
    page.close()
    assert not errors, errors
    assert idle1 == idle0, "renders went on after the replay ended"
    assert np.abs(np.subtract(*poses)).max() > 1e-3, poses
    assert playing is True
