// bartop operator console: talks only to the REST API and the /api/events websocket.
"use strict";

const API = {
  tasks: "/api/tasks",
  jobs: "/api/jobs",
  job: (id) => `/api/jobs/${id}`,
  jobAction: (id, action) => `/api/jobs/${id}/${action}`,
  tree: (id) => `/api/jobs/${id}/tree`,
  nodeAction: (id, node, action) => `/api/jobs/${id}/nodes/${node}/${action}`,
  robot: "/api/robot",
  estop: "/api/robot/estop",
  release: "/api/robot/release",
  health: "/api/health",
  executor: "/api/executor",
  executorResume: "/api/executor/resume",
  cameraImage: (name) => `/api/cameras/${name}/image.jpg`,
  events: "/api/events",
};
// Event types this client handles (checked against the server's Event model by a test).
const EVENT_TYPES = ["state", "tree", "tree_delta", "job", "announce", "log", "estop", "error", "executor", "done"];
const JOB_ACTIONS = { queued: ["cancel"], running: ["pause", "cancel"], paused: ["resume", "cancel"],
  failed: ["retry"], cancelled: ["retry"], interrupted: ["retry"], succeeded: [] };

const $ = (sel) => document.querySelector(sel);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null) e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
};

const ui = { tasks: new Map(), jobs: new Map(), tree: null, treeJob: null, estop: false, ws: null,
  backoffMs: 500, simT: 0, plots: {}, lastPlot: 0 };

function notice(text) {
  const n = $("#notice");
  if (!text) { n.hidden = true; n.textContent = ""; return; }
  n.hidden = false; n.textContent = text;
}

async function api(method, url, body) {
  let resp;
  try {
    resp = await fetch(url, { method, headers: body ? { "content-type": "application/json" } : {},
      body: body ? JSON.stringify(body) : undefined, credentials: "same-origin" });
  } catch (err) {
    notice("The server is not answering (restarting?). The console reconnects by itself.");
    return null;
  }
  let data = null;
  try { data = await resp.json(); } catch (err) { data = null; }
  if (resp.status === 401) {
    notice("Not logged in, or the session is no longer valid: open the URL `bartop serve` printed (…/?token=…).");
    return null;
  }
  if (!resp.ok) {
    const detail = data && data.detail ? data.detail : `${resp.status} ${resp.statusText}`;
    notice(`${method} ${url}: ${detail}`);
    return null;
  }
  return data;
}

// ---------------------------------------------------------------- task picker and params form
function fieldFor(name, schema, required) {
  const wrap = el("div", { class: "field", "data-name": name });
  const label = el("label", {}, name + (required ? " *" : ""));
  wrap.append(label);
  const def = schema.default;
  if (schema.type === "boolean") {
    const input = el("input", { type: "checkbox", name });
    input.checked = def === undefined ? false : Boolean(def);
    label.prepend(input);
  } else if (schema.enum) {
    const sel = el("select", { name });
    for (const v of schema.enum) sel.append(el("option", { value: v }, v));
    if (def !== undefined) sel.value = def;
    label.append(" ", sel);
  } else if (schema.type === "array") {
    const n = schema.maxItems || schema.minItems || (Array.isArray(def) ? def.length : 3);
    for (let i = 0; i < n; i++) {
      const input = el("input", { type: "number", step: "any", name: `${name}.${i}`, required: required ? "" : undefined });
      if (Array.isArray(def)) input.value = def[i];
      label.append(" ", input);
    }
  } else {
    const input = el("input", { type: "number", step: "any", name, min: schema.exclusiveMinimum ?? schema.minimum,
      max: schema.maximum, required: required ? "" : undefined });
    if (def !== undefined) input.value = def;
    label.append(" ", input);
  }
  if (schema.description) wrap.append(el("div", { class: "hint" }, schema.description));
  return wrap;
}

function renderParamsForm(task) {
  const box = $("#params");
  box.replaceChildren();
  $("#task-desc").textContent = task.description;
  const schema = task.params_schema || {};
  const required = new Set(schema.required || []);
  for (const [name, prop] of Object.entries(schema.properties || {})) box.append(fieldFor(name, prop, required.has(name)));
}

function readParams(task) {
  const schema = task.params_schema || {};
  const out = {};
  for (const [name, prop] of Object.entries(schema.properties || {})) {
    if (prop.type === "boolean") { out[name] = $(`#params input[name="${name}"]`).checked; continue; }
    if (prop.enum) { out[name] = $(`#params select[name="${name}"]`).value; continue; }
    if (prop.type === "array") {
      const inputs = [...document.querySelectorAll(`#params input[name^="${name}."]`)];
      if (inputs.every((i) => i.value === "") && !(schema.required || []).includes(name)) continue;
      out[name] = inputs.map((i) => Number(i.value));
      continue;
    }
    const v = $(`#params input[name="${name}"]`).value;
    if (v !== "") out[name] = Number(v);
  }
  return out;
}

async function loadTasks() {
  const tasks = await api("GET", API.tasks);
  if (!tasks) return;
  const sel = $("#task-select");
  sel.replaceChildren();
  for (const t of tasks) { ui.tasks.set(t.name, t); sel.append(el("option", { value: t.name }, `${t.title} (${t.name})`)); }
  renderParamsForm(tasks[0]);
}

$("#task-select").addEventListener("change", (e) => renderParamsForm(ui.tasks.get(e.target.value)));
$("#job-form").addEventListener("submit", async (e) => {
  e.preventDefault();
  const task = ui.tasks.get($("#task-select").value);
  if (!task) return;
  const job = await api("POST", API.jobs, { task: task.name, params: readParams(task), on_failure: $("#on-failure").value });
  if (job) { notice(null); upsertJob(job); }
});

// ---------------------------------------------------------------- job queue
function upsertJob(job) {
  const known = ui.jobs.get(job.id);
  if (known && known.updated_at > job.updated_at) return; // a late, older copy
  ui.jobs.set(job.id, job);
  renderJobs();
  if (job.state === "running" || job.state === "paused") {
    $("#current-job").textContent = `job ${job.id} ${job.task}: ${job.state}`;
    if (ui.treeJob !== job.id) fetchTree(job.id);
  } else if (ui.treeJob === job.id) {
    $("#current-job").textContent = `job ${job.id} ${job.task}: ${job.state}`;
    fetchTree(job.id);
  }
}

function renderJobs() {
  const body = $("#jobs tbody");
  // Rows whose job didn't change are kept as they are, so a button under the pointer survives.
  const old = new Map([...body.children].map((tr) => [tr.dataset.job + "|" + tr.dataset.sig, tr]));
  const rows = [];
  const jobs = [...ui.jobs.values()].sort((a, b) => b.id - a.id).slice(0, 25);
  for (const j of jobs) {
    const sig = `${j.state}|${j.attempt}|${j.error || ""}`;
    const kept = old.get(`${j.id}|${sig}`);
    if (kept) { rows.push(kept); continue; }
    const actions = el("td");
    for (const a of JOB_ACTIONS[j.state] || []) {
      actions.append(el("button", { class: "small", "data-action": a, "data-job": j.id,
        onclick: async () => { const r = await api("POST", API.jobAction(j.id, a)); if (r) { notice(null); upsertJob(r); } } }, a));
    }
    const title = j.error ? `${j.state}: ${j.error}` : j.state;
    rows.push(el("tr", { "data-job": j.id, "data-sig": sig }, el("td", {}, j.id), el("td", {}, `${j.task}${j.attempt > 1 ? ` (#${j.attempt})` : ""}`),
      el("td", { class: `state ${j.state}`, title }, j.state), actions));
  }
  rows.forEach((tr, i) => { if (body.children[i] !== tr) body.insertBefore(tr, body.children[i] || null); });
  while (body.children.length > rows.length) body.lastChild.remove();
}

async function loadJobs() {
  const jobs = await api("GET", `${API.jobs}?limit=25`);
  if (!jobs) return;
  ui.jobs.clear();
  for (const j of jobs) ui.jobs.set(j.id, j);
  renderJobs();
  const live = jobs.find((j) => j.state === "running" || j.state === "paused");
  if (live) fetchTree(live.id); else if (jobs.length && ui.treeJob === null) fetchTree(jobs[0].id);
  const ex = await api("GET", API.executor);
  if (ex) $("#queue-state").textContent = ex.paused ? `Queue paused: ${ex.reason || ""}` : "";
}

// ---------------------------------------------------------------- behavior tree
async function fetchTree(jobId) {
  const job = ui.jobs.get(jobId);
  if (job && job.state === "queued") return; // no tree until it starts (the server says 404)
  const snap = await fetch(API.tree(jobId), { credentials: "same-origin" }).then((r) => (r.ok ? r.json() : null)).catch(() => null);
  if (snap) { ui.treeJob = jobId; ui.tree = snap; renderTree(); }
}

function indexNodes(node, map = new Map()) {
  map.set(node.id, node);
  for (const c of node.children || []) indexNodes(c, map);
  return map;
}

function renderNode(node, pausedOn, job) {
  const row = el("div", { class: "row" },
    el("span", { class: `status ${node.status}`, "data-node": node.id }, node.status),
    el("span", { class: "name" }, node.name),
    el("span", { class: "kind" }, node.kind !== "Behavior" && node.kind !== node.name ? node.kind : ""),
    el("span", { class: "counters" }, `#${node.id} ticks ${node.ticks} ✓${node.successes} ✗${node.failures}`));
  const box = el("div", { class: `node${node.id === pausedOn ? " paused-on" : ""}`, "data-id": node.id }, row);
  if (node.params && node.params.message) row.append(el("span", { class: "muted" }, `“${node.params.message}”`));
  if (node.id === pausedOn && job && job.state === "paused") {
    for (const a of ["retry", "skip"]) {
      row.append(el("button", { class: "small", "data-node-action": a, onclick: async () => {
        const r = await api("POST", API.nodeAction(job.id, node.id, a)); if (r) { notice(null); upsertJob(r); fetchTree(job.id); } } }, a));
    }
  }
  if (node.error) box.append(el("div", { class: "err" }, `${node.error.type || "error"}: ${node.error.message || JSON.stringify(node.error)}`));
  for (const c of node.children || []) box.append(renderNode(c, pausedOn, job));
  return box;
}

function renderTree() {
  const t = ui.tree;
  const box = $("#tree");
  if (!t || !t.root) { box.textContent = "No tree."; return; }
  box.classList.remove("muted");
  const job = ui.jobs.get(ui.treeJob);
  $("#tree-job").textContent = job ? `job ${job.id} · ${job.task} · ${t.state}` : `job ${ui.treeJob}`;
  box.replaceChildren(renderNode(t.root, t.paused_on, job));
}

function applyDelta(data) {
  if (!ui.tree || data.job_id !== ui.treeJob) return;
  const nodes = indexNodes(ui.tree.root);
  for (const [id, status] of data.changes || []) {
    const n = nodes.get(id);
    if (!n) continue;
    if (status === "success") n.successes += 1;
    if (status === "failure") n.failures += 1;
    n.status = status;
    const badge = document.querySelector(`.status[data-node="${id}"]`);
    if (badge) { badge.className = `status ${status}`; badge.textContent = status; }
  }
}

// ---------------------------------------------------------------- sensors
function makePlot(target, title, labels) {
  const series = [{}].concat(labels.map((l, i) => ({ label: l, stroke: `hsl(${(i * 360) / labels.length}, 70%, 60%)`, width: 1 })));
  const data = [[]].concat(labels.map(() => []));
  const plot = new uPlot({ title, width: target.clientWidth || 320, height: 140, series, scales: { x: { time: false } },
    axes: [{ stroke: "#8a93a3", grid: { stroke: "#2c323c" } }, { stroke: "#8a93a3", grid: { stroke: "#2c323c" } }],
    legend: { live: false } }, data, target);
  return { plot, data };
}

function pushPlot(p, t, values, keep = 300) {
  p.data[0].push(t);
  values.forEach((v, i) => p.data[i + 1].push(v));
  if (p.data[0].length > keep) for (const s of p.data) s.splice(0, s.length - keep);
}

function drawTactile(tactile) {
  for (const [pad, cells] of Object.entries(tactile)) {
    let canvas = document.querySelector(`#tactile canvas[data-pad="${pad}"]`);
    if (!canvas) {
      canvas = el("canvas", { width: 48, height: 72, "data-pad": pad });
      $("#tactile").append(el("div", { class: "pad" }, canvas, pad));
    }
    const ctx = canvas.getContext("2d");
    for (let i = 0; i < cells.length; i++) {
      const row = Math.floor(i / 4), col = i % 4;
      const v = Math.min(1, cells[i] / 5.0); // 5 N full scale
      ctx.fillStyle = `rgb(${Math.round(30 + 225 * v)}, ${Math.round(40 + 120 * v * (1 - v) * 4)}, ${Math.round(60 * (1 - v))})`;
      ctx.fillRect(col * 12, row * 12, 11, 11);
    }
  }
}

function onState(t, s) {
  ui.simT = t;
  $("#simtime").textContent = t.toFixed(2);
  setEstop(s.estop);
  const now = performance.now();
  if (now - ui.lastPlot < 66) return; // plots at ~15 Hz are plenty for a person
  ui.lastPlot = now;
  pushPlot(ui.plots.ft, t, [...s.ft.force, ...s.ft.torque]);
  pushPlot(ui.plots.tau, t, s.arm.tau);
  ui.plots.ft.plot.setData(ui.plots.ft.data);
  ui.plots.tau.plot.setData(ui.plots.tau.data);
  drawTactile(s.tactile);
}

// ---------------------------------------------------------------- feed, e-stop
function feed(kind, t, text) {
  const li = el("li", { class: kind }, el("span", { class: "t" }, (t || 0).toFixed(2)), text);
  const list = $("#feed");
  list.prepend(li);
  while (list.children.length > 200) list.lastChild.remove();
}

function setEstop(on) {
  if (on === ui.estop) return;
  ui.estop = on;
  $("#estop-banner").hidden = !on;
  $("#release").hidden = !on;
  document.body.classList.toggle("estopped", on);
}

$("#estop").addEventListener("click", async () => { const r = await api("POST", API.estop); if (r) { setEstop(true); feed("error", r.t, "E-STOP pressed"); } });
$("#release").addEventListener("click", async () => { const r = await api("POST", API.release); if (r) { setEstop(false); feed("log", r.t, "e-stop released"); notice(null); } });

// ---------------------------------------------------------------- live events, with reconnect
function onEvent(ev) {
  switch (ev.type) {
    case "state": onState(ev.t, ev.data); break;
    case "tree": if (ev.data.job_id !== undefined) { ui.treeJob = ev.data.job_id; ui.tree = ev.data; renderTree(); } break;
    case "tree_delta": applyDelta(ev.data); break;
    case "job": upsertJob(ev.data); if (["failed", "interrupted"].includes(ev.data.state) && ev.data.error) feed("error", ev.t, `job ${ev.data.id}: ${ev.data.error}`); break;
    case "announce": feed("announce", ev.t, `⚠ ${ev.data.message}`); break;
    case "log": feed("log", ev.t, ev.data.message || JSON.stringify(ev.data)); break;
    case "error": feed("error", ev.t, `${ev.data.path || ""} ${ev.data.message || JSON.stringify(ev.data)}`); break;
    case "estop": setEstop(Boolean(ev.data.estop)); break;
    case "executor": if (ev.data.job_id === ui.treeJob) fetchTree(ui.treeJob); break;
    case "done": if (ev.data.job_id !== undefined) fetchTree(ev.data.job_id); break;
    default: break;
  }
}

function connect() {
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const ws = new WebSocket(`${proto}//${location.host}${API.events}`);
  ui.ws = ws;
  $("#conn").dataset.state = "connecting"; $("#conn").textContent = "connecting…";
  ws.onopen = () => {
    ui.backoffMs = 500;
    $("#conn").dataset.state = "open"; $("#conn").textContent = "live";
    notice(null);
    loadJobs();
    if (!ui.tasks.size) loadTasks();
  };
  ws.onmessage = (m) => { try { onEvent(JSON.parse(m.data)); } catch (err) { feed("error", ui.simT, `bad event: ${err}`); } };
  ws.onclose = async () => {
    $("#conn").dataset.state = "closed"; $("#conn").textContent = "disconnected";
    // Tell a lost login from a restarting server: a 401 needs the operator, a restart doesn't.
    const r = await fetch(API.robot, { credentials: "same-origin" }).catch(() => null);
    if (r && r.status === 401) notice("Not logged in, or the session is no longer valid: open the URL `bartop serve` printed (…/?token=…).");
    else notice("Connection to the server lost; reconnecting…");
    setTimeout(connect, ui.backoffMs);
    ui.backoffMs = Math.min(ui.backoffMs * 2, 5000);
  };
  ws.onerror = () => {}; // onclose follows and handles it
}

// ---------------------------------------------------------------- cameras and health, polled
function refreshCameras() {
  if (ui.ws && ui.ws.readyState === WebSocket.OPEN) {
    const stamp = Date.now();
    $("#cam-rgb").src = `${API.cameraImage("head_rgb")}?t=${stamp}`;
    $("#cam-depth").src = `${API.cameraImage("tof")}?t=${stamp}`;
  }
}
$("#cam-rgb").addEventListener("error", () => {});
$("#cam-depth").addEventListener("error", () => {});

async function refreshHealth() {
  const h = await fetch(API.health).then((r) => (r.ok ? r.json() : null)).catch(() => null);
  if (h) { $("#rtf").textContent = h.rtf.toFixed(2); setEstop(h.estop); }
  if (ui.treeJob !== null) {
    const j = ui.jobs.get(ui.treeJob);
    if (j && (j.state === "running" || j.state === "paused")) fetchTree(ui.treeJob);
  }
}

window.addEventListener("DOMContentLoaded", () => {
  ui.plots.ft = makePlot($("#plot-ft"), "F/T (N, N·m)", ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"]);
  ui.plots.tau = makePlot($("#plot-tau"), "Joint torques (N·m)", ["j1", "j2", "j3", "j4", "j5", "j6", "j7"]);
  loadTasks();
  connect();
  setInterval(refreshCameras, 1000);
  setInterval(refreshHealth, 1000);
});
