// The forklift's safety layer (the `safety` events and the state's `safety`): a corner readout
// over the 3-D view (state, speed cap, arm limit, nearest person, why) and a small top-down
// sketch of the fields around the vehicle. Hidden for robots without a safety layer and while
// replaying. `drawSafety(ctx, status, toPx)` draws the same fields, people and camera tracks in world
// coordinates onto any 2-D canvas (a map panel passes its world -> pixel transform).
import { $, el } from "./dom.js";

const COLOUR = { warning: "#ffc828", protective: "#ff3c32", stop: "#ff0000", person: "#e63ce6", track: "#3cd2e6" };
const LABEL = { clear: "clear", warning: "WARNING · slowed", protective_stop: "PROTECTIVE STOP" };
const SKETCH_PX = 132;
const SKETCH_M = 7.0; // the sketch spans this many metres around the vehicle

function toWorld(pose, p) {
  const [x, y, yaw] = pose;
  const c = Math.cos(yaw), s = Math.sin(yaw);
  return [x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]];
}

function outline(ctx, pts, toPx, colour, width) {
  if (!pts || pts.length < 3) return;
  ctx.beginPath();
  pts.forEach((p, i) => { const [u, v] = toPx(p); if (i) ctx.lineTo(u, v); else ctx.moveTo(u, v); });
  ctx.closePath();
  ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.stroke();
}

// Fields (base frame in the status) and people (world) onto a canvas; toPx maps world xy.
export function drawSafety(ctx, status, toPx) {
  if (!status || !status.fields) return;
  const pose = status.base_pose || [0, 0, 0];
  const world = (poly) => (poly || []).map((p) => toWorld(pose, p));
  outline(ctx, world(status.fields.warning), toPx, COLOUR.warning, 1.5);
  const stopped = status.state === "protective_stop";
  outline(ctx, world(status.fields.protective), toPx, stopped ? COLOUR.stop : COLOUR.protective, stopped ? 3 : 1.5);
  ctx.fillStyle = COLOUR.person;
  for (const p of status.persons || []) {
    const [u, v] = toPx(p);
    ctx.fillRect(u - 2, v - 2, 4, 4);
  }
  // The vest camera's tracks: a ring and where they walk in the next second.
  ctx.strokeStyle = COLOUR.track; ctx.lineWidth = 1.5;
  for (const t of status.tracks || []) {
    const [x, y] = t.pos_xy_m, [vx, vy] = t.vel_xy_m_s;
    const [u, v] = toPx([x, y]), [u1, v1] = toPx([x + vx, y + vy]);
    ctx.beginPath(); ctx.arc(u, v, 4, 0, 2 * Math.PI); ctx.moveTo(u, v); ctx.lineTo(u1, v1); ctx.stroke();
  }
}

function line(s) {
  const bits = [LABEL[s.state] || s.state];
  if (s.speed_cap_m_s !== null && s.speed_cap_m_s !== undefined && s.state !== "protective_stop") {
    bits.push(`cap ${s.speed_cap_m_s.toFixed(2)} m/s`);
  }
  const arm = s.arm || {};
  if (arm.limited) {
    bits.push(`arm ×${Number(arm.joint_speed_scale).toFixed(2)}, tool ≤ ${arm.tcp_speed_max_m_s} m/s, ${arm.tcp_force_max_N} N`);
  }
  if (typeof s.nearest_person_m === "number") bits.push(`person ${s.nearest_person_m.toFixed(1)} m`);
  return bits.join(" · ");
}

export function createSafetyReadout() {
  const box = $("#safety");
  if (!box) return { onSafety() {}, onState() {} };
  const text = el("div", { class: "sf-line" });
  const why = el("div", { class: "sf-why" });
  const sketch = el("canvas", { width: SKETCH_PX, height: SKETCH_PX, "aria-hidden": "true" });
  Object.assign(box.style, {
    position: "absolute", right: "16px", bottom: "16px", pointerEvents: "none", maxWidth: "46%",
    background: "rgba(16, 19, 26, .82)", border: "1px solid #394150", borderRadius: "4px",
    padding: "3px 7px", fontSize: "12px", lineHeight: "1.45",
  });
  Object.assign(why.style, { color: "#9aa3b2", whiteSpace: "nowrap", overflow: "hidden", textOverflow: "ellipsis" });
  box.replaceChildren(sketch, text, why);
  let shownSeq = null;
  let lastDraw = 0;

  function draw(s) {
    const ctx = sketch.getContext("2d");
    if (!ctx) return;
    ctx.clearRect(0, 0, SKETCH_PX, SKETCH_PX);
    const [x0, y0, yaw] = s.base_pose || [0, 0, 0];
    const k = SKETCH_PX / SKETCH_M;
    // Vehicle-up sketch: +x of the vehicle points up the canvas.
    const c = Math.cos(yaw), sn = Math.sin(yaw);
    const toPx = ([x, y]) => {
      const dx = x - x0, dy = y - y0;
      const bx = c * dx + sn * dy, by = -sn * dx + c * dy;
      return [SKETCH_PX / 2 - by * k, SKETCH_PX * 0.6 - bx * k];
    };
    ctx.fillStyle = "#5a6272";
    const body = [[0.82, 0.42], [-1.4, 0.42], [-1.4, -0.42], [0.82, -0.42]].map((p) => toWorld([x0, y0, yaw], p));
    ctx.beginPath();
    body.forEach((p, i) => { const [u, v] = toPx(p); if (i) ctx.lineTo(u, v); else ctx.moveTo(u, v); });
    ctx.closePath(); ctx.fill();
    drawSafety(ctx, s, toPx);
  }

  function show(s) {
    if (!s) { box.hidden = true; return; }
    box.hidden = false;
    if (s.seq !== shownSeq) {
      shownSeq = s.seq;
      text.textContent = line(s);
      text.style.color = s.state === "protective_stop" ? COLOUR.stop : s.state === "warning" ? COLOUR.warning : "";
      text.style.fontWeight = s.state === "clear" ? "" : "600";
      why.textContent = (s.reasons || []).join("; ");
    }
    const now = performance.now();
    if (now - lastDraw > 100) { lastDraw = now; draw(s); } // the fields at up to 10 Hz
  }

  return {
    onSafety(d) { shownSeq = null; show(d); },
    onState(d) { show(d ? d.safety : null); },
  };
}
