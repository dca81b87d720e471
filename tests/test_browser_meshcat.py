"""Real-browser checks of the MeshCat pages and the widget front end (Debian chromium).

Headless chromium renders MeshCat's WebGL in software with the flags measured in
``shared/GUIDE.md``; pages are served to it from memory through playwright's routing, so
no port is opened and nothing is downloaded.
"""

from __future__ import annotations

import base64
import io
import os
import time

import numpy as np
import pytest
from browser_support import MARKS

pytestmark = MARKS

ORIGIN = "http://ismpc-edu.test"


def _open(browser, files: dict[str, str], entry: str = "index.html", ready="meshcatReady"):
    page = browser.new_page(viewport={"width": 800, "height": 600})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))

    def serve(route):
        name = route.request.url[len(ORIGIN) + 1:]
        if name not in files:
            return route.fulfill(status=404, body="")
        ctype = "text/javascript" if name.endswith(".mjs") else "text/html"
        return route.fulfill(status=200, body=files[name], content_type=ctype)

    page.route(f"{ORIGIN}/**", serve)
    page.goto(f"{ORIGIN}/{entry}")
    page.wait_for_function(f"window.{ready} === true", timeout=30_000)
    page.wait_for_timeout(400)  # a few animation frames
    return page, errors


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _robot_mask(img: np.ndarray) -> np.ndarray:
    """Pixels of the test robot's orange under Phong shading (not sky, grid or overlays)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 120) & (r - b > 90) & (g > 0.2 * r) & (g < 0.8 * r) & (b < 0.45 * r)


def _centre(img: np.ndarray) -> np.ndarray:
    h, w = img.shape[:2]
    return img[h // 6: 5 * h // 6, w // 6: 5 * w // 6]


def test_exported_page_shows_the_robot(browser):
    from test_meshcat_helpers import make_bot, set_pose

    from ismpc_edu.viz.meshcat_scene import MeshcatScene

    sk = make_bot()
    set_pose(sk, 0.0)
    full, empty = MeshcatScene(), MeshcatScene()
    full.add_robot(sk, "bot")
    com = np.asarray(sk.getCOM())
    for s in (full, empty):
        s.frame_camera(com, distance=0.9)
        s.set_property("/Axes", "visible", False)  # its x axis is red-orange too
    t0 = time.perf_counter()
    page, errors = _open(browser, {"index.html": full.static_html()})
    png = page.screenshot()
    shot = _pixels(png)
    if os.environ.get("ISMPC_SCREENSHOTS"):
        open(os.path.join(os.environ["ISMPC_SCREENSHOTS"], "robot.png"), "wb").write(png)
    page.close()
    page, errors2 = _open(browser, {"index.html": empty.static_html()})
    blank = _pixels(page.screenshot())
    page.close()
    print(f"two pages loaded and captured in {time.perf_counter() - t0:.1f} s")
    assert not errors and not errors2, errors + errors2
    n_robot = int(_robot_mask(_centre(shot)).sum())
    n_empty = int(_robot_mask(_centre(blank)).sum())
    print(f"robot-coloured pixels in the centre: {n_robot} (empty scene: {n_empty})")
    assert n_empty < 20
    assert n_robot > 2000  # framed: the robot is big, not a few pixels


def test_recorded_animation_plays_and_moves_the_robot(browser):
    from test_meshcat_helpers import make_bot, set_pose

    from ismpc_edu.viz.recording import RunRecorder, animation_html

    sk = make_bot()
    rec = RunRecorder(sk, "bot")
    for k in range(201):  # 2 s at 100 Hz, walking 0.4 m sideways (along -y of the view)
        t = k / 100
        set_pose(sk, 0.0)
        q = sk.getPositions()
        q[4] = 0.2 * t
        sk.setPositions(q)
        rec.record(t, sk, com=sk.getCOM())
    page, errors = _open(browser, {"index.html": animation_html([rec.finish()])})
    assert not errors, errors
    t1 = page.evaluate("viewer.animator.time")
    page.wait_for_timeout(600)
    t2 = page.evaluate("viewer.animator.time")
    print(f"animation time {t1:.3f} s -> {t2:.3f} s")
    assert page.evaluate("viewer.animator.playing") is True
    duration = page.evaluate("viewer.animator.duration")
    assert duration == pytest.approx(2.0, abs=0.04)
    # it advances (the 2 s animation loops: a loaded machine may wrap between the reads)
    assert (t2 - t1) % duration > 0.2
    # the controls MeshCat draws for animations are there (play / pause / time scrubber)
    labels = page.evaluate(
        "Array.from(document.querySelectorAll('.dg .property-name')).map(e => e.textContent)"
    )
    assert {"play", "pause", "reset", "time"} <= set(labels)

    centroids = []
    for when in (0.0, 1.95):
        page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({when})")
        page.wait_for_timeout(250)
        mask = _robot_mask(_pixels(page.screenshot()))
        assert mask.sum() > 500
        centroids.append(np.argwhere(mask).mean(axis=0))
    page.close()
    shift = np.linalg.norm(centroids[1] - centroids[0])
    print(f"robot image centroid moved {shift:.0f} px between t = 0 and t = 1.95 s")
    assert shift > 40


WIDGET_HOST = """<!DOCTYPE html><html><body style="margin:0">
<div id="host" style="width: 640px"></div>
<script type="module">
const listeners = {};
window.sentToKernel = [];
const model = {
  get: (k) => ({ height: 360 })[k],
  on: (ev, cb) => { (listeners[ev] = listeners[ev] || []).push(cb); },
  off: (ev, cb) => { listeners[ev] = (listeners[ev] || []).filter((f) => f !== cb); },
  send: (msg) => { window.sentToKernel.push(msg); },
};
window.deliver = (content, encoded) => {
  const buffers = encoded.map((s) => {
    const bin = atob(s), u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new DataView(u.buffer);  // what ipywidgets hands to msg:custom listeners
  });
  for (const cb of listeners["msg:custom"] || []) cb(content, buffers);
};
const mod = await import("./widget.mjs");
const el = document.getElementById("host");
window.cleanup = await mod.default.render({ model, el });
window.meshcatReady = true;
</script></body></html>"""


def test_widget_front_end_decodes_kernel_buffers(browser, monkeypatch):
    import comm
    from test_meshcat_helpers import make_bot, set_pose
    from test_meshcat_widget import RecordingComm

    from ismpc_edu.viz.meshcat_scene import MeshcatScene
    from ismpc_edu.viz.meshcat_widget import widget_esm

    RecordingComm.sent = []
    monkeypatch.setattr(comm, "create_comm", RecordingComm)
    sk = make_bot()
    set_pose(sk, 0.0)
    scene = MeshcatScene("widget", height=360)
    scene.add_robot(sk, "bot")
    scene.frame_camera(np.asarray(sk.getCOM()), distance=0.9)

    page, errors = _open(browser, {"index.html": WIDGET_HOST, "widget.mjs": widget_esm()})
    ready = page.evaluate("window.sentToKernel")
    assert ready and ready[0]["type"] == "ready"
    view = ready[0]["view"]
    # the kernel side answers exactly as it does in Jupyter
    RecordingComm.sent.clear()
    scene.widget.comm.handle_msg({"content": {"data": {"method": "custom", "content": ready[0]}},
                                  "buffers": []})
    content, buffers = [(d["content"], b) for k, d, b in RecordingComm.sent
                        if k == "comm_msg"][-1]
    assert content["view"] == view
    encoded = [base64.b64encode(b).decode() for b in buffers]
    page.evaluate("([c, b]) => deliver(c, b)", [{**content, "view": "someone-else"}, encoded])
    assert page.evaluate("document.querySelector('.ismpc-meshcat').dataset.commands") is None
    page.evaluate("([c, b]) => deliver(c, b)", [content, encoded])
    page.wait_for_timeout(400)
    assert not errors, errors
    n = page.evaluate("document.querySelector('.ismpc-meshcat').dataset.commands")
    assert int(n) == len(buffers)
    box = page.locator("#host canvas").bounding_box()
    assert box["height"] == pytest.approx(360, abs=1)  # sized to the widget, not the window
    shot = _pixels(page.locator("#host").screenshot())
    n_robot = int(_robot_mask(_centre(shot)).sum())
    print(f"widget view: {len(buffers)} commands decoded, {n_robot} robot pixels")
    assert n_robot > 1000
    # new commands followed by a live figure's frame (what a dashboard press sends): the
    # view renders on the next animation frames, not after the 40 ms quiet fallback
    after = page.evaluate("""async ([c, b]) => {
        const w = document.querySelector('.ismpc-meshcat');
        const frame = () => new Promise((r) => requestAnimationFrame(r));
        await frame();
        const before = Number(w.dataset.renders);
        deliver(c, b);
        window.dispatchEvent(new Event('ismpc-figure-frame'));
        await frame(); await frame();
        return Number(w.dataset.renders) - before;
    }""", [content, encoded])
    assert after == 1, f"{after} renders in the two frames after the figure's frame"
    page.evaluate("window.cleanup()")
    assert page.evaluate("document.getElementById('host').children.length") == 0
    page.close()
