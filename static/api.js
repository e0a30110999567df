// The REST routes the console uses (checked against the OpenAPI schema by a test) and one
// request helper that turns failures into a notice instead of an exception.
import { notice } from "./dom.js";

export const API = {
  tasks: "/api/tasks",
  jobs: "/api/jobs",
  job: (id) => `/api/jobs/${id}`,
  jobAction: (id, action) => `/api/jobs/${id}/${action}`,
  tree: (id) => `/api/jobs/${id}/tree`,
  jobEvents: (id) => `/api/jobs/${id}/events`,
  nodeAction: (id, node, action) => `/api/jobs/${id}/nodes/${node}/${action}`,
  breakpoint: (id, node) => `/api/jobs/${id}/nodes/${node}/breakpoint`,
  robot: "/api/robot",
  estop: "/api/robot/estop",
  release: "/api/robot/release",
  health: "/api/health",
  executor: "/api/executor",
  cameras: "/api/cameras",
  cameraImage: (name) => `/api/cameras/${name}/image.jpg`,
  detections: (name) => `/api/cameras/${name}/detections`,
  handOverlay: (name) => `/api/cameras/${name}/hand_overlay`,
  events: "/api/events",
  map: "/api/map",
  base: "/api/base",
  jobReplay: (id) => `/api/jobs/${id}/replay`,
  jobReplayFrame: (id) => `/api/jobs/${id}/replay/frame`,
  jobReplayImage: (id, name) => `/api/jobs/${id}/replay/image/${name}`,
};

// `bartop replay FILE` serves one recording under /api/replay (not on a live server, so these
// are checked against the replay app's schema, in tests/replay).
export const REPLAY_API = {
  replay: "/api/replay",
  replayFrame: "/api/replay/frame",
  replayImage: (name) => `/api/replay/image/${name}`,
};

const REQUEST_TIMEOUT_MS = 15000;

export const LOGIN_HINT = "Not logged in, or the session is no longer valid: open the URL `bartop serve` printed (…/?token=…).";

// method, url, JSON body; returns the parsed answer or null (having said why in the notice).
// quiet: a 404 is an expected answer (no tree yet), not worth a notice.
export async function request(method, url, body, { quiet = false } = {}) {
  let resp;
  try {
    // A bounded wait: a request that never answers must not block the panel that polls it.
    resp = await fetch(url, { method, headers: body ? { "content-type": "application/json" } : {},
      body: body ? JSON.stringify(body) : undefined, credentials: "same-origin",
      signal: AbortSignal.timeout(REQUEST_TIMEOUT_MS) });
  } catch (err) {
    notice("The server is not answering (restarting?). The console reconnects by itself.");
    return null;
  }
  let data = null;
  try { data = await resp.json(); } catch (err) { data = null; }
  if (resp.status === 401) { notice(LOGIN_HINT); return null; }
  if (!resp.ok) {
    if (!(quiet && resp.status === 404)) {
      const detail = data && data.detail ? data.detail : `${resp.status} ${resp.statusText}`;
      notice(`${method} ${url}: ${detail}`);
    }
    return null;
  }
  return data;
}
