// Camera tiles from /api/cameras: an RGB view with the running job's detections drawn over it
// (and, on a stereo camera, the last hand track: the FK hand and the tracked hand), and a depth
// view with its colour legend in metres.
import { $, el } from "./dom.js";
import { API, request } from "./api.js";

const OVERLAY = "#ffe14a";
// The hand track's two outlines (server/routes/cameras.py hand_overlay).
const HAND_FK = "#ff5a36", HAND_SEEN = "#36e0ff";

// The server's depth colour map (server/routes/cameras.py): near warm, far cool, none black.
function depthColour(x) {
  return `rgb(${Math.round(255 * (1 - x))}, ${Math.round(255 * (1 - Math.abs(2 * x - 1)))}, ${Math.round(255 * x)})`;
}

function legend(range) {
  const [near, far] = range;
  const canvas = el("canvas", { width: 240, height: 12, class: "legend-bar", "aria-hidden": "true" });
  const ctx = canvas.getContext("2d");
  for (let i = 0; i < canvas.width; i++) { ctx.fillStyle = depthColour(i / (canvas.width - 1)); ctx.fillRect(i, 0, 1, 12); }
  const mid = (near + far) / 2;
  return el("div", { class: "legend", "data-range": `${near},${far}` }, canvas,
    el("div", { class: "legend-ticks" }, el("span", {}, `${near.toFixed(1)} m`), el("span", {}, `${mid.toFixed(2)} m`),
      el("span", {}, `${far.toFixed(1)} m`)),
    el("div", { class: "hint" }, "depth along the optical axis; black: no return"));
}

function handLegend() {
  const swatch = (colour, dashed) => el("span", {
    class: "swatch",
    style: `display: inline-block; width: 18px; vertical-align: middle; border-top: 2px ${dashed ? "dashed" : "solid"} ${colour}`,
  });
  return el("div", { class: "hand-legend", style: "display: none; gap: 10px; flex-wrap: wrap; font-size: 11px; margin-top: 4px" },
    el("span", { "data-key": "fk" }, swatch(HAND_FK, true), " FK hand"),
    el("span", { "data-key": "tracked" }, swatch(HAND_SEEN, false), " tracked hand"),
    el("span", { class: "hand-status" }, ""));
}

function tile(kind, cams) {
  const select = el("select", { "aria-label": `${kind} camera` });
  for (const c of cams) select.append(el("option", { value: c.name }, `${c.name} ${c.width}×${c.height}`));
  const img = el("img", { alt: `${kind} camera image` });
  const overlay = el("canvas", { class: "overlay", "aria-hidden": "true" });
  const fig = el("figure", { class: `cam ${kind}` }, el("div", { class: "frame" }, img, overlay),
    el("figcaption", {}, select));
  const hand = kind === "rgb" ? handLegend() : null;
  if (hand) fig.append(hand);
  return { fig, select, img, overlay, hand, cams: new Map(cams.map((c) => [c.name, c])) };
}

function drawDetections(t, dets) {
  const cam = t.cams.get(t.select.value);
  const w = t.img.clientWidth, h = t.img.clientHeight;
  t.overlay.width = w; t.overlay.height = h;
  const ctx = t.overlay.getContext("2d");
  ctx.clearRect(0, 0, w, h);
  if (!cam || !w) return;
  const s = w / cam.width;
  ctx.strokeStyle = OVERLAY; ctx.fillStyle = OVERLAY; ctx.lineWidth = 1.5;
  ctx.font = "11px system-ui, sans-serif";
  for (const d of dets) {
    ctx.beginPath();
    for (const [i, j] of d.edges) {
      ctx.moveTo(d.outline_px[i][0] * s, d.outline_px[i][1] * s);
      ctx.lineTo(d.outline_px[j][0] * s, d.outline_px[j][1] * s);
    }
    ctx.stroke();
    const x = Math.max(2, Math.min(w - 60, d.box_px[0] * s)), y = Math.max(12, d.box_px[1] * s - 3);
    ctx.fillText(`${d.name} ${d.score.toFixed(2)}`, x, y);
  }
  t.overlay.dataset.count = String(dets.length);
}

// The last hand track over the image: FK outline dashed, tracked outline solid. Called after
// drawDetections (which sized and cleared the canvas).
function drawHand(t, ov) {
  const cam = t.cams.get(t.select.value);
  const w = t.overlay.width;
  const n = { fk: 0, tracked: 0 };
  if (cam && w && ov && ov.status !== "none") {
    const s = w / cam.width;
    const ctx = t.overlay.getContext("2d");
    ctx.lineWidth = 1.5;
    for (const [key, colour, dash] of [["fk", HAND_FK, [4, 3]], ["tracked", HAND_SEEN, []]]) {
      ctx.strokeStyle = colour; ctx.setLineDash(dash);
      ctx.beginPath();
      for (const line of ov[key]) {
        line.forEach(([u, v], i) => (i ? ctx.lineTo(u * s, v * s) : ctx.moveTo(u * s, v * s)));
      }
      ctx.stroke();
      n[key] = ov[key].length;
    }
    ctx.setLineDash([]);
  }
  t.overlay.dataset.handFk = String(n.fk);
  t.overlay.dataset.handTracked = String(n.tracked);
  if (!t.hand) return;
  t.hand.style.display = n.fk || n.tracked ? "flex" : "none"; // an inline display beats [hidden]
  const off = ov && ov.fk_offset_mm !== null && ov.fk_offset_mm !== undefined ? ` · seen ${ov.fk_offset_mm.toFixed(1)} mm from FK` : "";
  t.hand.querySelector(".hand-status").textContent = ov && ov.status !== "none"
    ? `${ov.status} at t = ${ov.t.toFixed(1)} s, p = ${ov.probability.toFixed(2)}${off}` : "";
}

export function createCameraPanel() {
  const box = $("#cams");
  const list = $("#detections");
  let tiles = [];
  return {
    async load() {
      if (tiles.length) return;
      const cams = await request("GET", API.cameras);
      if (!cams) return;
      box.replaceChildren();
      tiles = [];
      for (const kind of ["rgb", "depth"]) {
        const of = cams.filter((c) => c.kind === kind);
        if (!of.length) continue;
        const t = tile(kind, of);
        if (kind === "depth" && of[0].depth_range_m) t.fig.append(legend(of[0].depth_range_m));
        t.img.addEventListener("error", () => {});
        box.append(t.fig);
        tiles.push(t);
      }
    },
    // A replay: each tile shows its camera's recorded frame (urlFor(name) -> URL, or null when
    // that camera was not recorded); frameT: the frame times the replay reported.
    showRecorded(urlFor, frameT) {
      for (const t of tiles) {
        const name = t.select.value;
        const url = urlFor(name);
        t.overlay.getContext("2d").clearRect(0, 0, t.overlay.width, t.overlay.height);
        t.img.dataset.frameT = frameT[name] === null || frameT[name] === undefined ? "" : String(frameT[name]);
        t.img.title = url ? `recorded frame at ${t.img.dataset.frameT || "–"} s` : `${name} was not recorded`;
        t.img.alt = url ? `${name} recorded frame` : `${name}: not recorded`;
        if (!url) { t.img.removeAttribute("src"); continue; }
        if (t.img.getAttribute("src") !== url) t.img.src = url;
      }
      list.replaceChildren();
    },
    // Polled: new images for the chosen cameras, and the detections over the RGB one.
    async refresh() {
      const stamp = Date.now();
      for (const t of tiles) {
        t.img.src = `${API.cameraImage(t.select.value)}?t=${stamp}`;
        if (!t.fig.classList.contains("rgb")) continue;
        const [dets, ov] = await Promise.all([
          request("GET", API.detections(t.select.value), undefined, { quiet: true }),
          request("GET", API.handOverlay(t.select.value), undefined, { quiet: true }),
        ]);
        // Both drawn in one go: the canvas is never seen cleared between them.
        drawDetections(t, dets || []);
        drawHand(t, ov);
        list.replaceChildren(...(dets || []).map((d) => el("li", {}, `${d.name} · score ${d.score.toFixed(2)}`)));
      }
    },
  };
}
