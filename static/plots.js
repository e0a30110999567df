// Sensor plots (uPlot, vendored): wrist F/T, joint torques, and the finger pressure pads.
import uPlot from "./vendor/uplot/uPlot.esm.js";
import { $, el } from "./dom.js";

const KEEP = 300;
const PLOT_PERIOD_MS = 66; // ~15 Hz is plenty for a person

function makePlot(target, title, labels) {
  const series = [{}].concat(labels.map((l, i) => ({ label: l, stroke: `hsl(${(i * 360) / labels.length}, 70%, 60%)`, width: 1 })));
  const data = [[]].concat(labels.map(() => []));
  const plot = new uPlot({ title, width: target.clientWidth || 320, height: 140, series, scales: { x: { time: false } },
    axes: [{ stroke: "#8a93a3", grid: { stroke: "#2c323c" } }, { stroke: "#8a93a3", grid: { stroke: "#2c323c" } }],
    legend: { live: false } }, data, target);
  return { plot, data };
}

function push(p, t, values) {
  p.data[0].push(t);
  values.forEach((v, i) => p.data[i + 1].push(v));
  if (p.data[0].length > KEEP) for (const s of p.data) s.splice(0, s.length - KEEP);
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

export function createSensorPanel() {
  let ft = null, tau = null, last = 0;
  return {
    onState(t, s) {
      const now = performance.now();
      if (now - last < PLOT_PERIOD_MS) return;
      last = now;
      if (s.ft && !ft) ft = makePlot($("#plot-ft"), "F/T (N, N·m)", ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"]);
      if (s.arm && !tau) tau = makePlot($("#plot-tau"), "Joint torques (N·m)", s.arm.tau.map((_, i) => `j${i + 1}`));
      if (ft) push(ft, t, [...s.ft.force, ...s.ft.torque]);
      if (tau) push(tau, t, s.arm.tau);
      drawTactile(s.tactile);
    },
  };
}
