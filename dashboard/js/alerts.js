// Allergen alerts: the open ones (the panel turns red while there are any), each with the
// spectrum that caused it as a small plot next to the classifier's limits, acknowledged with a
// note; and the recent acknowledged ones with who acknowledged them and what they wrote.
// The plot is SVG built with DOM calls: no HTML strings anywhere.
import { change, getJson } from "./api.js";
import { fill, hooks, row, say, time } from "./dom.js";
import { zoneName } from "./state.js";

const SVG = "http://www.w3.org/2000/svg";
const NOTE_MAX = 1000;
const shown = new Set();  // alert ids whose spectrum is open
const spectra = new Map();  // id -> the alert with its spectrum (it never changes)

function svg(tag, attrs, text) {
  const el = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  if (text !== undefined) el.textContent = text;
  return el;
}

// The spectrum as a line, absorbance over wavelength, with the axis ends labelled.
function spectrumPlot(s) {
  const W = 320, H = 120, L = 34, B = 18;
  const root = svg("svg", { viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: "img",
    "aria-label": `spectrum, ${s.wavelengths_nm.length} points`, class: "spectrum" });
  const xs = s.wavelengths_nm, ys = s.absorbance;
  if (!xs.length) return root;
  const x0 = xs[0], x1 = xs[xs.length - 1];
  const lo = Math.min(...ys), hi = Math.max(...ys), pad = (hi - lo) * 0.05 || 0.01;
  const px = (x) => L + ((x - x0) / (x1 - x0 || 1)) * (W - L - 4);
  const py = (y) => 4 + (1 - (y - lo + pad) / (hi - lo + 2 * pad)) * (H - B - 4);
  root.append(svg("rect", { x: L, y: 4, width: W - L - 4, height: H - B - 4, class: "frame" }));
  const points = xs.map((x, i) => `${px(x).toFixed(1)},${py(ys[i]).toFixed(1)}`).join(" ");
  root.append(svg("polyline", { points, class: "line" }));
  root.append(svg("text", { x: L, y: H - 4 }, `${Math.round(x0)} nm`));
  root.append(svg("text", { x: W - 4, y: H - 4, "text-anchor": "end" }, `${Math.round(x1)} nm`));
  root.append(svg("text", { x: L - 3, y: 12, "text-anchor": "end" }, hi.toFixed(2)));
  root.append(svg("text", { x: L - 3, y: H - B, "text-anchor": "end" }, lo.toFixed(2)));
  root.append(svg("text", { x: 4, y: (H - B) / 2, transform: `rotate(-90 10 ${(H - B) / 2})`,
    "text-anchor": "middle" }, "absorbance"));
  return root;
}

// One bar per test: the value against its class limit (the tick). Inside: that class.
function limitBars(s) {
  const W = 260, rowH = 34;
  const tests = [
    ...(s.limit > 0 ? [["class statistic (distance and Q)", s.statistic, s.limit]] : []),
    ["Mahalanobis distance", s.distance, s.distance_limit],
    ["Q residual", s.q_residual, s.q_limit],
  ];
  const H = rowH * tests.length + 18;
  const root = svg("svg", { viewBox: `0 0 ${W} ${H}`, width: W,
    height: H, role: "img", "aria-label": "class limits", class: "limits" });
  root.append(svg("text", { x: 0, y: 12 },
    `${s.label}, p = ${Number(s.score).toFixed(2)}${s.unknown ? " (beyond limits)" : ""}`));
  tests.forEach(([name, value, limit], i) => {
    const y = 18 + i * rowH;
    const has = typeof limit === "number" && limit > 0;
    const scale = has ? Math.max(value, limit) * 1.15 : Math.max(value, 1e-9) * 1.15;
    const w = (v) => Math.max(1, (v / scale) * (W - 8));
    const over = has && value > limit;
    root.append(svg("rect", { x: 0, y: y + 14, width: W - 8, height: 10, class: "track" }));
    root.append(svg("rect", { x: 0, y: y + 14, width: w(value), height: 10,
      class: over ? "bar over" : "bar" }));
    if (has) root.append(svg("line", { x1: w(limit), x2: w(limit), y1: y + 10, y2: y + 28,
      class: "limit" }));
    root.append(svg("text", { x: 0, y: y + 10 }, has
      ? `${name} ${value.toFixed(2)} / limit ${limit.toFixed(2)}`
      : `${name} ${value.toFixed(3)} (no limit)`));
  });
  return root;
}

async function evidence(id, cell) {
  try {
    let a = spectra.get(id);
    if (!a) {
      a = await getJson(`alerts/${id}`);
      spectra.set(id, a);
    }
    if (!a.spectrum) {
      cell.replaceChildren("No spectrum was kept with this alert.");
      return;
    }
    const box = document.createElement("div");
    box.className = "evidence";
    box.append(spectrumPlot(a.spectrum), limitBars(a.spectrum));
    cell.replaceChildren(box);
  } catch (e) {
    cell.replaceChildren(`spectrum: ${e.message}`);
  }
}

function spectrumRow(a, columns) {
  const tr = document.createElement("tr");
  tr.className = "evidence-row";
  const td = document.createElement("td");
  td.colSpan = columns;
  td.textContent = "loading the spectrum…";
  tr.appendChild(td);
  evidence(a.id, td);
  return tr;
}

function toggle(a) {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = shown.has(a.id) ? "hide spectrum" : "spectrum";
  b.disabled = !a.has_spectrum;
  b.setAttribute("aria-expanded", String(shown.has(a.id)));
  b.addEventListener("click", () => {
    if (shown.has(a.id)) shown.delete(a.id); else shown.add(a.id);
    hooks.changed();
  });
  return b;
}

// The note field and the button that acknowledges with it.
function acknowledge(a) {
  const form = document.createElement("form");
  form.className = "ack";
  const note = document.createElement("input");
  note.maxLength = NOTE_MAX;
  note.placeholder = "what was done";
  note.setAttribute("aria-label", `note for alert ${a.id}`);
  note.id = `ack-note-${a.id}`;
  const go = document.createElement("button");
  go.type = "submit";
  go.textContent = "acknowledge";
  form.append(note, go);
  form.addEventListener("submit", async (e) => {
    e.preventDefault();
    try {
      await change("POST", `alerts/${a.id}/ack`, { note: note.value.trim() });
      say(`alert ${a.id} acknowledged`);
      hooks.changed();
    } catch (err) {
      say(err.message, true);
    }
  });
  return form;
}

// Time to contain: from the hit to a robot setting off for the zone, then to the zone cleaned.
const seconds = (s) => (s < 90 ? `${Math.round(s)} s` : `${Math.round(s / 60)} min`);
function containment(a) {
  if (a.time_to_contain_s === null || a.time_to_contain_s === undefined) return "waiting";
  const clean = a.time_to_clean_s === null || a.time_to_clean_s === undefined
    ? "cleaning" : `clean in ${seconds(a.time_to_clean_s)}`;
  return `in ${seconds(a.time_to_contain_s)} · ${clean}`;
}

export function renderAlerts(alerts) {
  // Keep a note being typed across the redraws the event stream causes.
  const typing = document.activeElement?.id?.startsWith("ack-note-") ? document.activeElement : null;
  const rows = [];
  for (const a of alerts) {
    rows.push(row([
      a.id, time(a.at), a.allergen, a.sensor, a.robot, a.zone === null ? null : zoneName(a.zone),
      a.task, containment(a), toggle(a), acknowledge(a),
    ]));
    if (shown.has(a.id)) rows.push(spectrumRow(a, 10));
  }
  const drafts = new Map([...document.querySelectorAll("#alerts input")].map((i) => [i.id, i.value]));
  fill("alerts", rows, "alerts-empty");
  for (const [id, value] of drafts) {
    const input = document.getElementById(id);
    if (input) input.value = value;
  }
  if (typing) document.getElementById(typing.id)?.focus();
  document.getElementById("alerts-panel").classList.toggle("alarm", alerts.length > 0);
  renderHistory();
}

async function renderHistory() {
  try {
    const all = await getJson("alerts?limit=20");
    const done = all.filter((a) => a.acknowledged);
    const rows = [];
    for (const a of done) {
      rows.push(row([
        a.id, time(a.at), a.allergen, a.zone === null ? null : zoneName(a.zone), containment(a),
        time(a.acknowledged), a.acknowledged_by, a.acknowledged_note || "–", toggle(a),
      ]));
      if (shown.has(a.id)) rows.push(spectrumRow(a, 9));
    }
    fill("alert-history", rows, "alert-history-empty");
  } catch (_) {
    // The main refresh reports an unreachable robocleand.
  }
}
