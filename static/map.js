// The 2-D map panel of a mobile base (APPLE's forklift on the warehouse scene): the static
// occupancy map (GET /api/map), the named zones, the planned reference path, the goal, the
// base's true trace (the simulation's pose, as the 3-D view shows it) and its localised
// estimate beside it, the base's footprint, and the pallet detection. Fed by `base` events;
// hidden on scenes without a base.
//
// Drawing hook for other overlays (e.g. safety fields, people tracks):
//   const remove = mapPanel.addLayer((ctx, view) => { ... });
// `fn` runs on every redraw, after the map, path and traces and before the base's footprint,
// with the canvas's 2-D context in CSS pixels and `view` = { toPx([x, y]) -> [px, py] (world
// metres to canvas pixels, y up), pxPerM, base (the last `base` event's data, or null), map
// (GET /api/map's answer) }. Call `mapPanel.redraw()` when a layer's own data changed; the
// returned `remove()` takes the layer off. A layer that throws is logged and skipped.
import { API, request } from "./api.js";
import { $ } from "./dom.js";

const TRACE_MAX = 4000; // points per trace (~7 min at 10 Hz), the oldest dropped first
const TRACE_STEP_M = 0.02; // a new trace point only once the base moved this far
const JUMP_M = 1.0; // a pose jump (a scene reset, a teleport) breaks the trace line
const MAX_HEIGHT_PX = 420;
const PATH_WIDTH_PX = 6; // a band under the 1.5 px traces: both stay visible where they coincide
const COLOURS = {
  free: "#1b1f26", occupied: "#6d7686", zone: "rgba(120, 170, 255, 0.12)", zoneLine: "#5a78a8",
  path: "#4fd1ff", goal: "#4fd1ff", truth: "#f5f7fa", estimate: "#ff9f43",
  pallet: "#7bd88f", palletUnsure: "#ffd86b", base: "rgba(245, 247, 250, 0.85)",
};

function decodeMap(m) {
  // Row 0 is y = origin: draw it at the bottom (the canvas flips y in toPx, the image here).
  const img = document.createElement("canvas");
  img.width = m.width; img.height = m.height;
  const ctx = img.getContext("2d");
  const data = ctx.createImageData(m.width, m.height);
  const free = [0x1b, 0x1f, 0x26], occ = [0x6d, 0x76, 0x86];
  let i = 0;
  m.runs.forEach((n, k) => {
    const c = k % 2 ? occ : free;
    for (let j = 0; j < n; j++, i++) {
      const row = Math.floor(i / m.width), col = i % m.width;
      const o = ((m.height - 1 - row) * m.width + col) * 4;
      data.data[o] = c[0]; data.data[o + 1] = c[1]; data.data[o + 2] = c[2]; data.data[o + 3] = 255;
    }
  });
  ctx.putImageData(data, 0, 0);
  return img;
}

function pushTrace(trace, xy) {
  const last = trace[trace.length - 1];
  if (last) {
    const d = Math.hypot(xy[0] - last[0], xy[1] - last[1]);
    if (d < TRACE_STEP_M) return;
    if (d > JUMP_M) trace.push(null); // a gap, not a line across the hall
  }
  trace.push(xy);
  if (trace.length > TRACE_MAX) trace.splice(0, trace.length - TRACE_MAX);
}

function polyline(ctx, view, pts) {
  ctx.beginPath();
  let pen = false;
  for (const p of pts) {
    if (!p) { pen = false; continue; }
    const [x, y] = view.toPx(p);
    if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
  }
  ctx.stroke();
}

// A pose's body-frame rectangles (x_min, x_max, y_min, y_max) as a polygon each.
function drawRects(ctx, view, pose, rects) {
  const [px, py, yaw] = pose, c = Math.cos(yaw), s = Math.sin(yaw);
  for (const [x0, x1, y0, y1] of rects) {
    ctx.beginPath();
    [[x0, y0], [x1, y0], [x1, y1], [x0, y1]].forEach(([bx, by], i) => {
      const [u, v] = view.toPx([px + c * bx - s * by, py + s * bx + c * by]);
      if (i) ctx.lineTo(u, v); else ctx.moveTo(u, v);
    });
    ctx.closePath();
    ctx.stroke();
  }
}

function drawArrow(ctx, view, pose, lengthM) {
  const [x, y, yaw] = pose;
  const a = view.toPx([x, y]), b = view.toPx([x + lengthM * Math.cos(yaw), y + lengthM * Math.sin(yaw)]);
  ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
  ctx.beginPath(); ctx.arc(a[0], a[1], 3, 0, 2 * Math.PI); ctx.fill();
}

export function createMapPanel() {
  const panel = $("#map-panel"), canvas = $("#map-canvas"), status = $("#map-status");
  let map = null, image = null, scene = null, loading = false, last = null, pending = false;
  let nextTry = 0; // a failed map load is retried, at most every 2 s
  const truth = [], estimate = [], layers = [];
  let view = null;

  function layout() {
    if (!map) return null;
    const [x0, x1, y0, y1] = map.extent_m;
    const width = canvas.parentElement.clientWidth || 400;
    const pxPerM = Math.min(width / (x1 - x0), MAX_HEIGHT_PX / (y1 - y0));
    const w = Math.round((x1 - x0) * pxPerM), h = Math.round((y1 - y0) * pxPerM);
    const dpr = devicePixelRatio || 1; // a global of the page (sharp lines on HiDPI screens)
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
      canvas.style.width = `${w}px`; canvas.style.height = `${h}px`;
    }
    return { pxPerM, dpr, w, h, toPx: ([x, y]) => [(x - x0) * pxPerM, (y1 - y) * pxPerM] };
  }

  function draw() {
    pending = false;
    view = layout();
    if (!view) return;
    const ctx = canvas.getContext("2d");
    ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(image, 0, 0, view.w, view.h);
    ctx.lineJoin = "round"; ctx.lineCap = "round";
    ctx.font = "11px system-ui, sans-serif";
    for (const z of map.zones) {
      ctx.strokeStyle = COLOURS.zoneLine; ctx.fillStyle = COLOURS.zone; ctx.lineWidth = 1;
      ctx.setLineDash([4, 3]);
      const [hx, hy] = z.half_xy_m;
      drawRects(ctx, view, z.pose, [[-hx, hx, -hy, hy]]);
      ctx.setLineDash([]);
      const [u, v] = view.toPx([z.pose[0] - hx, z.pose[1] + hy]);
      ctx.fillStyle = "#9fb6dc"; ctx.fillText(z.name, u + 2, v - 3);
    }
    const d = last;
    if (d && d.path && d.path.length > 1) {
      ctx.strokeStyle = COLOURS.path; ctx.lineWidth = PATH_WIDTH_PX;
      polyline(ctx, view, d.path);
    }
    if (d && d.goal) {
      ctx.strokeStyle = COLOURS.goal; ctx.fillStyle = COLOURS.goal; ctx.lineWidth = 2;
      drawArrow(ctx, view, d.goal, 0.6);
    }
    // The estimate dashed over the true trace: where they agree both stay visible.
    ctx.lineWidth = 2;
    ctx.strokeStyle = COLOURS.truth; polyline(ctx, view, truth);
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = COLOURS.estimate; ctx.setLineDash([4, 6]); polyline(ctx, view, estimate);
    ctx.setLineDash([]);
    if (d && d.detection) {
      const [hx, hy] = map.pallet_half_xy_m;
      ctx.strokeStyle = d.detection.usable ? COLOURS.pallet : COLOURS.palletUnsure; ctx.lineWidth = 2;
      drawRects(ctx, view, d.detection.pose, [[-hx, hx, -hy, hy]]);
    }
    for (const fn of layers) {
      ctx.save();
      try { fn(ctx, { toPx: view.toPx, pxPerM: view.pxPerM, base: last, map }); } catch (err) { console.warn("map layer failed", err); }
      ctx.restore();
    }
    if (d) {
      ctx.strokeStyle = COLOURS.base; ctx.lineWidth = 1.5;
      drawRects(ctx, view, d.pose, map.footprint_m);
      ctx.fillStyle = COLOURS.truth; ctx.strokeStyle = COLOURS.truth; drawArrow(ctx, view, d.pose, 0.5);
      if (d.estimate) { ctx.fillStyle = COLOURS.estimate; ctx.strokeStyle = COLOURS.estimate; drawArrow(ctx, view, d.estimate, 0.5); }
    }
  }

  function redraw() {
    if (pending || !map) return;
    pending = true;
    requestAnimationFrame(draw);
  }

  async function load(forScene) {
    if (loading || performance.now() < nextTry) return;
    loading = true;
    nextTry = performance.now() + 2000;
    const m = await request("GET", API.map, undefined, { quiet: true });
    loading = false;
    if (!m || m.scene !== forScene) return; // retried on the next event
    map = m; image = decodeMap(m); scene = forScene;
    redraw();
  }

  function describe(d) {
    const parts = [`${d.mode}`, `v ${d.speed_m_s.toFixed(2)} m/s`, `steer ${(d.steer_rad * 180 / Math.PI).toFixed(1)}°`];
    if (d.tracking) parts.push(`cross ${(d.tracking.cross_m * 100).toFixed(1)} cm`, `heading ${(d.tracking.heading_rad * 180 / Math.PI).toFixed(1)}°`);
    if (d.estimate) parts.push(`estimate off ${(Math.hypot(d.estimate[0] - d.pose[0], d.estimate[1] - d.pose[1]) * 100).toFixed(1)} cm`);
    if (d.detection) parts.push(d.detection.usable ? "pallet detected" : "pallet seen (unsure)");
    return parts.join(" · ");
  }

  new ResizeObserver(() => redraw()).observe(panel);

  return {
    onBase(d) {
      panel.hidden = false;
      document.querySelector("main").classList.add("has-map");
      if (d.scene !== scene) {
        truth.length = 0; estimate.length = 0;
        if (scene !== null) map = null; // another scene: its own map
        load(d.scene);
      }
      pushTrace(truth, d.pose.slice(0, 2));
      if (d.estimate) pushTrace(estimate, d.estimate.slice(0, 2));
      last = d;
      status.textContent = describe(d);
      redraw();
    },
    addLayer(fn) {
      layers.push(fn);
      redraw();
      return () => { const i = layers.indexOf(fn); if (i >= 0) layers.splice(i, 1); redraw(); };
    },
    redraw,
    // For tests and layers: the canvas's current mapping (null before the map loaded).
    view: () => view && { toPx: view.toPx, pxPerM: view.pxPerM },
  };
}
