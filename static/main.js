// bartop operator console: wires the panels to the REST API and the /api/events stream.
// Each panel owns its own state; this module only routes events and answers between them.
import { API, request } from "./api.js";
import { connect } from "./events.js";
import { createFeed } from "./feed.js";
import { createHeader } from "./header.js";
import { createJobsPanel, LIVE } from "./jobs.js";
import { createTreePanel } from "./tree.js";
import { createCameraPanel } from "./cameras.js";
import { createSensorPanel } from "./plots.js";
import { createReplay } from "./replay.js";
import { createFixtureReadout } from "./fixtures.js";
import { createMapPanel } from "./map.js";
import { createSafetyReadout, drawSafety } from "./safety.js";

const feed = createFeed();
const header = createHeader(feed);
const sensors = createSensorPanel();
const cameras = createCameraPanel();
const fixtures = createFixtureReadout();
// Exported for overlays that draw on the map (`mapPanel.addLayer`, see map.js).
export const mapPanel = createMapPanel();
const safety = createSafetyReadout();
// The safety fields and people over the map: the latest status from the state stream.
let lastSafety = null;
mapPanel.addLayer((ctx, view) => drawSafety(ctx, lastSafety, view.toPx));
let currentId = null; // the job the header, tree and feed show
let tree = null;
let historyFor = null;

// The console follows a job: the live one, else the newest that ran. A reload picks the same
// one from the API and replays its feed from GET /api/jobs/{id}/events.
async function follow(job) {
  if (replay.active()) { header.setJob(job.id === currentId ? job : jobs.get(currentId) || job); return; }
  const switching = currentId !== job.id;
  if (switching && currentId !== null && !LIVE.has(job.state)) {
    const cur = jobs.get(currentId);
    if (cur && LIVE.has(cur.state)) return; // a queued or old job doesn't take over a live one
  }
  if (job.state === "queued" && currentId !== null) return;
  currentId = job.id;
  header.setJob(job);
  if (job.state === "queued") return;
  tree.show(job);
  loadHistory();
}

// The current job's feed from the API; retried by the poll until it has answered once.
async function loadHistory() {
  const id = currentId;
  if (id === null || historyFor === id) return;
  const events = await request("GET", `${API.jobEvents(id)}?limit=200`, undefined, { quiet: true });
  if (events && currentId === id && historyFor !== id) { historyFor = id; feed.load(events); }
}

const jobs = createJobsPanel((job) => {
  if (replay.active()) return; // the replay's panels show the recording, not the queue's news
  if (job.id === currentId || LIVE.has(job.state) || currentId === null) follow(job);
  if (["failed", "interrupted"].includes(job.state) && job.error) feed.add("error", 0, `job ${job.id}: ${job.error}`, `job-error|${job.id}|${job.error}`);
}, (job) => (standalone ? replay.open(null, { standalone: true }) : openReplay(job)));
tree = createTreePanel((job) => jobs.upsert(job));

// Replaying a finished job: the tree, plots, cameras and feed follow the timeline until
// "Back to live" (the live events keep coming but leave those panels alone meanwhile).
const replay = createReplay({ tree, sensors, cameras, feed, header }, backToLive);
async function openReplay(job) {
  currentId = job.id;
  header.setJob(job);
  await replay.open(job);
}
async function backToLive() {
  feed.clear();
  historyFor = null;
  const job = await jobs.load();
  currentId = null;
  if (job) follow(job); else header.setJob(null);
}

// While replaying, only the queue and the e-stop take live news.
const REPLAY_LIVE = new Set(["job", "estop"]);

function onEvent(ev) {
  const d = ev.data || {};
  if (ev.type === "state") fixtures.onState(replay.active() ? null : d); // live only
  if (ev.type === "state") { safety.onState(replay.active() ? null : d); lastSafety = replay.active() ? null : d.safety || null; }
  if (ev.type === "safety" && !replay.active()) safety.onSafety(d);
  if (replay.active() && !REPLAY_LIVE.has(ev.type)) return;
  switch (ev.type) {
    case "state": header.setSimTime(ev.t); header.setEstop(Boolean(d.estop)); sensors.onState(ev.t, d); break;
    case "tree": if (d.job_id !== undefined && d.job_id === tree.jobId()) tree.refresh(); break;
    case "tree_delta": tree.applyDelta(d); break;
    case "job": jobs.upsert(d); break;
    case "announce": case "log": case "error": if (d.job_id === undefined || d.job_id === currentId) feed.addEvent(ev); break;
    case "estop": header.setEstop(Boolean(d.estop)); break;
    case "audio": sensors.onAudio(d); break;
    case "base": mapPanel.onBase(d); sensors.onBase(d); break;
    case "executor": case "done": if (d.job_id === tree.jobId()) { tree.refresh(); feed.addEvent(ev); } break;
    default: break;
  }
}

// `bartop replay FILE` says mode "replay" in its health: then there is no robot and no event
// stream, only the recording's timeline.
const standalone = await fetch(API.health).then((r) => (r.ok ? r.json() : null))
  .then((h) => Boolean(h && h.mode === "replay")).catch(() => false);
const stream = standalone ? { isOpen: () => false } : connect({
  async open() {
    await jobs.loadTasks();
    await cameras.load();
    const job = await jobs.load();
    if (replay.active()) return;
    if (job) follow(job); else header.setJob(null);
  },
  event: onEvent,
});
if (standalone) {
  document.body.classList.add("replay-only");
  const conn = document.querySelector("#conn");
  conn.dataset.state = "replay"; conn.textContent = "replay";
  await cameras.load();
  const list = await jobs.load();
  const index = await replay.open(null, { standalone: true });
  if (index && index.job) { currentId = index.job.id; header.setJob(index.job); }
  else if (!index && list === null) header.setJob(null);
}

async function poll() {
  if (standalone) return;
  const h = await fetch(API.health).then((r) => (r.ok ? r.json() : null)).catch(() => null);
  if (h) { header.setRtf(h.rtf); header.setEstop(h.estop); }
  if (replay.active()) return;
  loadHistory();
  const j = currentId !== null ? jobs.get(currentId) : null;
  if (j && LIVE.has(j.state)) {
    tree.refresh(); // counters and ticks are not in the deltas
    // A job event lost while the socket was down must not leave the header stale.
    const fresh = await request("GET", API.job(j.id), undefined, { quiet: true });
    if (fresh) jobs.upsert(fresh);
  }
}

// Alt+1..6 jump to a panel; the tree panel hands focus on to its rows.
document.addEventListener("keydown", (e) => {
  if (!e.altKey || e.ctrlKey || e.metaKey) return;
  const panel = document.querySelectorAll("main > .panel")[Number(e.key) - 1];
  if (panel) { e.preventDefault(); (panel.querySelector("[data-focus]") || panel).focus(); }
});

setInterval(() => { if (stream.isOpen() && !replay.active()) cameras.refresh(); }, 1000);
setInterval(poll, 1000);
