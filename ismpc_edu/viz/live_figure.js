// Live figure of the dashboards (ismpc_edu.viz.live_figure.LiveFigure).
//
// The kernel sends the figure's static part once as a PNG (`background`: axes, ticks,
// labels, legends, static lines; again only when a limit changes) and, on every update,
// only the moving lines: their vertices in canvas pixels (`coords`, float32 x, y pairs)
// and their styles (`styles`). This view draws the background, the lines on top, and then
// the legends' pixels of the background again (`legends`: rectangles), so that no moving
// line covers a legend.

function f32(view) {
  if (!view || !view.byteLength) return new Float32Array(0);
  if (view.byteOffset % 4 === 0) {
    return new Float32Array(view.buffer, view.byteOffset, view.byteLength / 4);
  }
  const copy = new Uint8Array(view.byteLength);
  copy.set(new Uint8Array(view.buffer, view.byteOffset, view.byteLength));
  return new Float32Array(copy.buffer);
}

function marker(ctx, m, x, y, s, st) {
  // s: marker size in pixels (matplotlib's markersize)
  ctx.beginPath();
  switch (m) {
    case ".": ctx.arc(x, y, s / 4, 0, 2 * Math.PI); break;
    case "o": ctx.arc(x, y, s / 2, 0, 2 * Math.PI); break;
    case "|": ctx.moveTo(x, y - s / 2); ctx.lineTo(x, y + s / 2); break;
    case "_": ctx.moveTo(x - s / 2, y); ctx.lineTo(x + s / 2, y); break;
    case "+": ctx.moveTo(x, y - s / 2); ctx.lineTo(x, y + s / 2);
      ctx.moveTo(x - s / 2, y); ctx.lineTo(x + s / 2, y); break;
    case "x": ctx.moveTo(x - s / 2, y - s / 2); ctx.lineTo(x + s / 2, y + s / 2);
      ctx.moveTo(x - s / 2, y + s / 2); ctx.lineTo(x + s / 2, y - s / 2); break;
    case "s": ctx.rect(x - s / 2, y - s / 2, s, s); break;
    case "^": ctx.moveTo(x, y - s / 2); ctx.lineTo(x + s / 2, y + s / 2);
      ctx.lineTo(x - s / 2, y + s / 2); ctx.closePath(); break;
    case "v": ctx.moveTo(x, y + s / 2); ctx.lineTo(x + s / 2, y - s / 2);
      ctx.lineTo(x - s / 2, y - s / 2); ctx.closePath(); break;
    case "D": ctx.moveTo(x, y - s / 2); ctx.lineTo(x + s / 2, y);
      ctx.lineTo(x, y + s / 2); ctx.lineTo(x - s / 2, y); ctx.closePath(); break;
    default: ctx.arc(x, y, s / 2, 0, 2 * Math.PI);
  }
  const filled = !"|_+x".includes(m) && st.mfc;
  if (filled) { ctx.fillStyle = st.mfc; ctx.fill(); }
  if (st.mec && st.mew > 0) {
    ctx.strokeStyle = st.mec; ctx.lineWidth = st.mew; ctx.setLineDash([]); ctx.stroke();
  }
}

function drawLine(ctx, xy, st) {
  const n = st.n, o = 2 * st.o;
  if (n === 0) return;
  ctx.save();
  if (st.clip) { ctx.beginPath(); ctx.rect(...st.clip); ctx.clip(); }
  ctx.globalAlpha = st.alpha;
  if (st.lw > 0 && st.c) {
    ctx.beginPath();
    let pen = false;
    for (let i = 0; i < n; i++) {
      const x = xy[o + 2 * i], y = xy[o + 2 * i + 1];
      if (!Number.isFinite(x) || !Number.isFinite(y)) { pen = false; continue; }
      if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
    }
    ctx.strokeStyle = st.c;
    ctx.lineWidth = st.lw;
    ctx.lineJoin = "round";
    ctx.lineCap = st.dash ? "butt" : "square";
    ctx.setLineDash(st.dash || []);
    ctx.lineDashOffset = st.dash_offset || 0;
    ctx.stroke();
  }
  if (st.m) {
    for (let i = 0; i < n; i++) {
      const x = xy[o + 2 * i], y = xy[o + 2 * i + 1];
      if (Number.isFinite(x) && Number.isFinite(y)) marker(ctx, st.m, x, y, st.ms, st);
    }
  }
  ctx.restore();
}

async function decode(view) {
  if (!view || !view.byteLength) return null;
  const bytes = new Uint8Array(view.buffer, view.byteOffset, view.byteLength);
  return await createImageBitmap(new Blob([bytes], { type: "image/png" }));
}

// matplotlib's own widget figures (ipympl: the course's pyplot figures under
// `%matplotlib widget`) have a fixed pixel size; in a narrow output area (JupyterLab at
// 1280 px with the file browser open) they would be cut on the right. Scale them down
// to the output's width instead, as images are (one style for the page).
const FIT_IPYMPL = `
.jupyter-matplotlib-figure, .jupyter-matplotlib-canvas-container { max-width: 100%; }
.jupyter-matplotlib-canvas-div { max-width: 100%; height: auto !important; }
.jupyter-matplotlib-canvas-div canvas { max-width: 100%; height: auto !important; }
`;

function fitMatplotlibFigures() {
  if (document.getElementById("ismpc-fit-ipympl")) return;
  const style = document.createElement("style");
  style.id = "ismpc-fit-ipympl";
  style.textContent = FIT_IPYMPL;
  document.head.appendChild(style);
}

function render({ model, el }) {
  fitMatplotlibFigures();
  const canvas = document.createElement("canvas");
  canvas.className = "ismpc-live-figure-canvas";
  el.classList.add("ismpc-live-figure");
  el.appendChild(canvas);
  const ctx = canvas.getContext("2d");
  let bg = null, bgId = -1, loading = null, frames = 0;

  function ratio() {
    return window.devicePixelRatio || 1;
  }

  // The figure fits the width it is given (the output area of JupyterLab with its file
  // browser open, Voila, a phone): never wider than the model's width, scaled down to
  // the element's width when that is less. The kernel renders the background for the
  // shown size (pixel_ratio = screen ratio x scale, below), the lines are drawn scaled.
  el.style.display = "block";
  el.style.minWidth = "0";
  el.style.width = "100%";
  // the element's width as the ResizeObserver last reported it: reading clientWidth in
  // paint() would force a layout of the whole page (JupyterLab's, after the status text
  // changed) before the frame is drawn
  let avail = -1;
  function shown() {
    const w = model.get("width");
    if (el.style.maxWidth !== w + "px") { el.style.maxWidth = w + "px"; avail = -1; }
    if (avail < 0) avail = el.clientWidth;
    return avail > 0 && avail < w ? avail : w;
  }
  let scale = 1;

  function size() {
    // the backing store has the screen's device pixels of the shown size; drawing is in
    // the model's CSS pixels (the transform scales them to the shown size)
    const w = model.get("width"), h = model.get("height");
    const cw = shown();
    scale = cw / w;
    const ch = Math.round(h * scale);
    const dpr = ratio();
    if (canvas.width !== Math.round(cw * dpr) || canvas.height !== Math.round(ch * dpr)) {
      canvas.width = Math.round(cw * dpr);
      canvas.height = Math.round(ch * dpr);
      canvas.style.width = cw + "px";
      canvas.style.height = ch + "px";
    }
    canvas.dataset.scale = scale.toFixed(4);
    ctx.setTransform(dpr * scale, 0, 0, dpr * scale, 0, 0);
    return [w, h];
  }

  // At a fractional devicePixelRatio (1.25, 1.5: laptops, projectors, browser zoom) the
  // layout can put the canvas at a fractional device-pixel position, and the compositor
  // then resamples the whole canvas (every line and letter blurred by half a pixel):
  // shift the canvas onto the device-pixel grid (less than one device pixel).
  let shift = [0, 0], snapQueued = false;
  function snap() {
    snapQueued = false;
    if (!canvas.isConnected) return;
    const dpr = ratio();
    const r = canvas.getBoundingClientRect();
    const x = (r.left - shift[0]) * dpr, y = (r.top - shift[1]) * dpr;
    const next = [(Math.round(x) - x) / dpr, (Math.round(y) - y) / dpr];
    if (Math.abs(next[0] - shift[0]) > 1e-3 || Math.abs(next[1] - shift[1]) > 1e-3) {
      shift = next;
      canvas.style.transform = (next[0] || next[1])
        ? `translate(${next[0]}px, ${next[1]}px)` : "";
    }
    canvas.dataset.shift = shift.map((v) => v.toFixed(3)).join(",");
  }
  function queueSnap() {
    if (!snapQueued) { snapQueued = true; requestAnimationFrame(snap); }
  }

  function paint() {
    if (!bg) return;
    const [w, h] = size();
    ctx.drawImage(bg, 0, 0, w, h);
    const xy = f32(model.get("coords"));
    for (const st of model.get("styles")) drawLine(ctx, xy, st);
    const sx = bg.width / w, sy = bg.height / h;
    for (const [x, y, bw, bh] of model.get("legends")) {
      ctx.drawImage(bg, x * sx, y * sy, bw * sx, bh * sy, x, y, bw, bh);
    }
    frames += 1;
    canvas.dataset.frames = String(frames);
    // tell a 3D view waiting to render (meshcat_widget.js) that this frame is drawn
    window.dispatchEvent(new Event("ismpc-figure-frame"));
    canvas.dataset.background = `${bgId}:${bg.width}x${bg.height}`;
    queueSnap();
    if (ratio() !== asked) watchRatio();
    if (wanted() !== askedFor) askRatio();
  }

  async function update() {
    const want = model.get("background_id");
    if (want !== bgId) {
      if (!loading) {
        loading = (async () => {
          for (;;) {
            const id = model.get("background_id");
            const img = await decode(model.get("background"));
            if (img) { if (bg && bg.close) bg.close(); bg = img; }
            bgId = id;
            if (model.get("background_id") === bgId) break;
          }
        })();
        try { await loading; } finally { loading = null; }
        paint();
      }
      return; // a decode in progress paints when it is done
    }
    paint();
  }

  // HiDPI: a background at the screen's pixel ratio (at most 2; the lines are drawn at
  // any ratio), asked again when the ratio changes (browser zoom, another screen: the
  // media query's event, and a check at each paint where no event comes, e.g. headless
  // chromium's device metrics override)
  let asked = 0, askedFor = 0;
  function wanted() {
    // quantized, so that resizing a window asks for a few renders, not one per pixel
    const v = Math.min(Math.max(ratio() * scale, 0.25), 2);
    return Math.round(v * 20) / 20;
  }
  function askRatio() {
    asked = ratio();
    askedFor = wanted();
    if (model.get("pixel_ratio") !== askedFor) {
      model.send({ type: "pixel-ratio", value: askedFor });
    }
  }
  let media = null;
  function onRatio() {
    watchRatio();
    paint();
    askRatio();
  }
  function watchRatio() {
    if (media) media.removeEventListener("change", onRatio);
    media = window.matchMedia(`(resolution: ${ratio()}dppx)`);
    media.addEventListener("change", onRatio);
  }
  let lastWidth = -1;
  function onResize() {
    queueSnap();
    avail = el.clientWidth;  // layout is up to date in a ResizeObserver callback
    const cw = shown();
    if (cw !== lastWidth) {
      lastWidth = cw;
      if (bg) paint();
      else { size(); if (wanted() !== askedFor) askRatio(); }
    }
  }
  const resized = new ResizeObserver(onResize);
  resized.observe(el);
  window.addEventListener("resize", queueSnap);
  window.addEventListener("scroll", queueSnap, { capture: true, passive: true });

  model.on("change:frame", update);
  // nothing drawn yet (a dashboard that draws on a button): ask the kernel for a frame
  if (model.get("frame") === 0) model.send({ type: "need-frame" });
  watchRatio();
  size();
  askRatio();
  update();
  return () => {
    model.off("change:frame", update);
    if (media) media.removeEventListener("change", onRatio);
    resized.disconnect();
    window.removeEventListener("resize", queueSnap);
    window.removeEventListener("scroll", queueSnap, { capture: true });
    if (bg && bg.close) bg.close();
  };
}

export default { render };
