// ismpc_edu live MeshCat view (anywidget front end).
//
// Python prepends MeshCat's own viewer bundle (meshcat/viewer/dist/main.min.js, a UMD
// bundle) with a local `module` object, so `MeshCat` below is the viewer library and no
// global is touched. The kernel sends custom messages {type: "meshcat", view?} whose
// binary buffers are msgpack-packed MeshCat commands, exactly as meshcat-python sends them
// to its server; each buffer goes to `viewer.handle_command_bytearray`.

function toBytes(buffer) {
  if (buffer instanceof Uint8Array) return buffer;
  if (buffer instanceof ArrayBuffer) return new Uint8Array(buffer);
  if (ArrayBuffer.isView(buffer)) {
    return new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.byteLength);
  }
  throw new TypeError("meshcat widget: unexpected buffer type " + typeof buffer);
}

function render({ model, el }) {
  const viewId = Math.random().toString(36).slice(2) + Date.now().toString(36);
  const wrapper = document.createElement("div");
  wrapper.className = "ismpc-meshcat";
  wrapper.style.position = "relative";
  wrapper.style.width = "100%";
  wrapper.style.height = model.get("height") + "px";
  wrapper.style.overflow = "hidden";
  const pane = document.createElement("div");
  pane.style.width = "100%";
  pane.style.height = "100%";
  wrapper.appendChild(pane);
  el.appendChild(wrapper);

  const viewer = new MeshCat.Viewer(pane);
  // MeshCat sizes itself to window.innerHeight; size it to our own pane instead.
  const setSize = viewer.set_3d_pane_size.bind(viewer);
  viewer.set_3d_pane_size = (w, h) => {
    setSize(w ?? (pane.clientWidth || 400), h ?? (pane.clientHeight || model.get("height")));
  };
  viewer.set_3d_pane_size();
  const observer = new ResizeObserver(() => viewer.set_3d_pane_size());
  observer.observe(pane);

  // When to render after commands arrive. A browser without a GPU renders WebGL in
  // software (13-14 ms for notebook 04's 560x320 view in Debian chromium, plus the
  // compositing), and a frame rendered while a dashboard's figure frame waits to be
  // drawn delays that figure. So the view renders on the first animation frame after
  // a live figure (live_figure.js) has drawn a frame following the commands (the
  // dashboards send the 3D commands first, then the figure's frame), or once the
  // commands have paused for QUIET_MS (a view with no figure beside it, the ipympl
  // figures, a stream of frames). `data-renders` counts the frames rendered: what the
  // student sees change (benchmarks time it).
  const QUIET_MS = 40;
  let lastCommand = 0;
  let figureFrame = 0;
  const onFigureFrame = () => { figureFrame = performance.now(); };
  window.addEventListener("ismpc-figure-frame", onFigureFrame);
  let renders = 0;
  // A view out of sight (notebook 04's sits below the 720 px fold while its sliders are
  // used; scrolled away; a hidden tab) neither renders nor asks for animation frames:
  // its software WebGL frame is composited with the page's next frame, so it delayed
  // the figure's frame on the screen (measured: ismpc-edu bench --browser, lab_nb04).
  // Commands still apply; the view renders the latest scene when it comes into view.
  let inView = true, looping = true;
  const seen = new IntersectionObserver((entries) => {
    inView = entries[entries.length - 1].isIntersecting;
    wrapper.dataset.inView = String(inView);
    if (inView && !looping) viewer.animate();
  });
  seen.observe(wrapper);
  viewer.animate = () => {
    if (!inView) { looping = false; return; }
    looping = true;
    requestAnimationFrame(() => viewer.animate());
    viewer.animator.update();
    const now = performance.now();
    if (viewer.needs_render && (figureFrame >= lastCommand || now - lastCommand >= QUIET_MS)) {
      viewer.render();
      renders += 1;
      wrapper.dataset.renders = String(renders);
    }
  };

  let received = 0;
  const onMessage = (msg, buffers) => {
    if (!msg || msg.type !== "meshcat") return;
    if (msg.view && msg.view !== viewId) return; // a replay addressed to another view
    lastCommand = performance.now();
    for (const buffer of buffers || []) {
      try {
        viewer.handle_command_bytearray(toBytes(buffer));
        received += 1;
      } catch (err) {
        console.error("meshcat widget: command failed", err);
      }
    }
    wrapper.dataset.commands = String(received);
  };
  model.on("msg:custom", onMessage);
  const onHeight = () => {
    wrapper.style.height = model.get("height") + "px";
  };
  model.on("change:height", onHeight);
  el.meshcatViewer = viewer;
  // ask the kernel for the current scene (addressed replay to this view only)
  model.send({ type: "ready", view: viewId });

  return () => {
    observer.disconnect();
    seen.disconnect();
    window.removeEventListener("ismpc-figure-frame", onFigureFrame);
    model.off("msg:custom", onMessage);
    model.off("change:height", onHeight);
    viewer.animate = () => {}; // stop the render loop
    viewer.renderer.dispose();
    if (viewer.renderer.forceContextLoss) viewer.renderer.forceContextLoss();
    wrapper.remove();
  };
}

export default { render };
