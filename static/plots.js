// Sensor plots (uPlot, vendored): wrist F/T, joint torques, gripper motor currents (APPLE's grip
// motor and belt drives, fractions of full scale), the finger pressure pads, and the mobile
// base's tracking error (the MPC's cross-track and heading errors, from `base` events).
import uPlot from "./vendor/uplot/uPlot.esm.js";
import { $, el } from "./dom.js";

const KEEP = 300;
const KEEP_TRACKING = 1200; // MPC steps: a whole route at the 10 Hz the events sample them
const PLOT_PERIOD_MS = 66; // ~15 Hz is plenty for a person

function makePlot(target, title, labels) {
  const series = [{}].concat(labels.map((l, i) => ({ label: l, stroke: `hsl(${(i * 360) / labels.length}, 70%, 60%)`, width: 1 })));
  const data = [[]].concat(labels.map(() => []));
  const plot = new uPlot({ title, width: target.clientWidth || 320, height: 140, series, scales: { x: { time: false } },
    axes: [{ stroke: "#8a93a3", grid: { stroke: "#2c323c" } }, { stroke: "#8a93a3", grid: { stroke: "#2c323c" } }],
    legend: { live: false } }, data, target);
  return { plot, data };
}

function push(p, t, values, keep = KEEP) {
  p.data[0].push(t);
  values.forEach((v, i) => p.data[i + 1].push(v));
  if (p.data[0].length > keep) for (const s of p.data) s.splice(0, s.length - keep);
  p.plot.setData(p.data);
}

function drawTactile(tactile) {
  for (const [pad, cells] of Object.entries(tactile || {})) {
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

// The microphones' spectrum (64 log bands, dB re full scale) and the drill-speed class.
function drawAudio(d) {
  const box = $("#audio");
  box.hidden = false;
  const canvas = $("#audio-spectrum");
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height, bands = d.spectrum_db || [];
  ctx.fillStyle = "#16191e";
  ctx.fillRect(0, 0, w, h);
  const lo = -110, hi = -10; // dBFS drawn bottom to top
  const bw = w / Math.max(bands.length, 1);
  ctx.fillStyle = "#4fa3e0";
  bands.forEach((db, i) => {
    const v = Math.max(0, Math.min(1, (db - lo) / (hi - lo)));
    ctx.fillRect(i * bw, h - v * h, Math.max(bw - 1, 1), v * h);
  });
  const edges = d.spectrum_edges_hz || [];
  const span = edges.length ? `${Math.round(edges[0])} Hz – ${Math.round(edges[edges.length - 1] / 1000)} kHz` : "";
  $("#audio-class").textContent = `drill: ${d.band} (margin ${Number(d.margin).toFixed(2)}), level ${Number(d.level_dbfs).toFixed(0)} dBFS · ${span}`;
}

export function createSensorPanel() {
  let ft = null, tau = null, cur = null, last = 0, track = null, lastTrackT = null;
  return {
    // The base's tracking error per MPC step (sampled by the 10 Hz `base` events), in
    // simulated time: cross-track [cm] and heading [deg]; a new route continues the plot.
    onBase(d) {
      const s = d.tracking;
      if (!s || s.t_s === lastTrackT) return;
      if (lastTrackT !== null && s.t_s < lastTrackT && track) { // a scene reset: time restarted
        track.data = track.data.map(() => []);
      }
      lastTrackT = s.t_s;
      if (!track) {
        $("#plot-track").hidden = false;
        track = makePlot($("#plot-track"), "Tracking error (cross cm, heading °)", ["cross [cm]", "heading [°]"]);
      }
      push(track, s.t_s, [s.cross_m * 100, (s.heading_rad * 180) / Math.PI], KEEP_TRACKING);
    },
    onState(t, s) {
      const now = performance.now();
      if (now - last < PLOT_PERIOD_MS) return;
      last = now;
      if (s.ft && !ft) ft = makePlot($("#plot-ft"), "F/T (N, N·m)", ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"]);
      if (s.arm && !tau) tau = makePlot($("#plot-tau"), "Joint torques (N·m)", s.arm.tau.map((_, i) => `j${i + 1}`));
      const currents = s.gripper_currents || {};
      if (Object.keys(currents).length && !cur) {
        $("#plot-gripper").hidden = false;
        cur = makePlot($("#plot-gripper"), "Gripper currents (fraction of max)",
          Object.keys(currents).map((n) => n.replace(/^belt_/, "").replace(/_motor$|_belt$/, "")));
      }
      if (ft) push(ft, t, [...s.ft.force, ...s.ft.torque]);
      if (cur) push(cur, t, Object.values(currents));
      if (tau) push(tau, t, s.arm.tau);
      drawTactile(s.tactile);
    },
    onAudio(d) { drawAudio(d); },
    // A replay's window of samples (GET .../replay/frame `plot`) and the state at its end.
    showSeries(series, state) {
      const n = series.t.length;
      if (n && series.ft[0].length && !ft) ft = makePlot($("#plot-ft"), "F/T (N, N·m)", ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"]);
      if (n && series.tau[0].length && !tau) tau = makePlot($("#plot-tau"), "Joint torques (N·m)", series.tau[0].map((_, i) => `j${i + 1}`));
      const columns = (rows, width) => Array.from({ length: width }, (_, i) => rows.map((r) => r[i]));
      if (ft) { ft.data = [series.t.slice(), ...columns(series.ft, 6)]; ft.plot.setData(ft.data); }
      if (tau) { tau.data = [series.t.slice(), ...columns(series.tau, tau.data.length - 1)]; tau.plot.setData(tau.data); }
      if (state) drawTactile(state.tactile);
    },
  };
}
