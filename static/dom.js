// Small DOM helpers shared by the panels (no state).

export const $ = (sel, root = document) => root.querySelector(sel);

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) {
    if (c === null || c === undefined) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

export function notice(text) {
  const n = $("#notice");
  if (!text) { n.hidden = true; n.textContent = ""; return; }
  n.hidden = false; n.textContent = text;
}

export const fmtT = (t) => (typeof t === "number" ? t.toFixed(2) : "–");
