// The /api/events websocket with reconnect; hands each event to the panel that wants it.
import { $, notice } from "./dom.js";
import { API, LOGIN_HINT } from "./api.js";

// Event types this client handles (checked against the server's Event model by a test).
export const EVENT_TYPES = ["state", "tree", "tree_delta", "job", "announce", "log", "estop", "error", "executor", "done", "audio", "base", "safety"];

// handlers: {open(), event(ev)}; returns {isOpen()}.
export function connect(handlers) {
  let ws = null;
  let backoffMs = 500;
  const conn = $("#conn");
  function open() {
    const proto = location.protocol === "https:" ? "wss:" : "ws:";
    ws = new WebSocket(`${proto}//${location.host}${API.events}`);
    conn.dataset.state = "connecting"; conn.textContent = "connecting…";
    ws.onopen = () => {
      backoffMs = 500;
      conn.dataset.state = "open"; conn.textContent = "live";
      notice(null);
      handlers.open();
    };
    ws.onmessage = (m) => {
      let ev;
      try { ev = JSON.parse(m.data); } catch (err) { return; }
      if (EVENT_TYPES.includes(ev.type)) handlers.event(ev);
    };
    ws.onclose = async () => {
      conn.dataset.state = "closed"; conn.textContent = "disconnected";
      // Tell a lost login from a restarting server: a 401 needs the operator, a restart doesn't.
      const r = await fetch(API.robot, { credentials: "same-origin" }).catch(() => null);
      notice(r && r.status === 401 ? LOGIN_HINT : "Connection to the server lost; reconnecting…");
      setTimeout(open, backoffMs);
      backoffMs = Math.min(backoffMs * 2, 5000);
    };
    ws.onerror = () => {}; // onclose follows and handles it
  }
  open();
  return { isOpen: () => ws !== null && ws.readyState === WebSocket.OPEN };
}
