// The header: simulated time, rtf, the current job and the always-visible e-stop (key: Escape).
import { $ } from "./dom.js";
import { API, request } from "./api.js";
import { notice } from "./dom.js";

export const ESTOP_KEY = "Escape";

export function createHeader(feed) {
  let estop = false;
  const job = $("#current-job");
  function setEstop(on) {
    if (on === estop) return;
    estop = on;
    $("#estop-banner").hidden = !on;
    $("#release").hidden = !on;
    document.body.classList.toggle("estopped", on);
  }
  async function press() {
    const r = await request("POST", API.estop);
    if (r) { setEstop(true); feed.add("error", r.t, "E-STOP pressed"); }
  }
  $("#estop").addEventListener("click", press);
  $("#release").addEventListener("click", async () => {
    const r = await request("POST", API.release);
    if (r) { setEstop(false); feed.add("log", r.t, "e-stop released"); notice(null); }
  });
  // Anywhere on the page, also inside a form field: stopping must never need the mouse.
  document.addEventListener("keydown", (e) => {
    if (e.key === ESTOP_KEY && !e.repeat) { e.preventDefault(); press(); }
  });
  return {
    setEstop,
    setSimTime(t) { $("#simtime").textContent = t.toFixed(2); },
    setRtf(rtf) { $("#rtf").textContent = rtf.toFixed(2); },
    setJob(j) {
      job.textContent = j ? `job ${j.id} ${j.task}: ${j.state}` : "no job";
      job.dataset.state = j ? j.state : "";
      job.title = j && j.error ? j.error : "";
    },
  };
}
