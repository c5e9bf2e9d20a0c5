// RoboClean dashboard: reads the control API, redraws on every server-sent event (and every few
// seconds in case the stream is down), and sends changes with the operator's bearer token.
// Text from the API is only ever set as textContent, never parsed as HTML.
"use strict";

const api = (path) => "/api/v1/" + path;
const state = { zones: [], map: null, tasks: [], alerts: [], robots: [] };

function token() {
  return sessionStorage.getItem("roboclean-token") || "";
}

async function getJson(path) {
  const r = await fetch(api(path), { cache: "no-store" });
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
  return r.json();
}

async function change(method, path, body) {
  const headers = { Authorization: "Bearer " + token() };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  const r = await fetch(api(path), {
    method,
    headers,
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await r.text();
  let reply = {};
  try { reply = text ? JSON.parse(text) : {}; } catch (_) { reply = { error: text }; }
  if (!r.ok) throw new Error(reply.error || `HTTP ${r.status}`);
  return reply;
}

function say(text, bad) {
  const m = document.getElementById("message");
  m.textContent = text;
  m.className = bad ? "bad" : "good";
}

// A table row from cell values; a value that is a Node is inserted as is.
function row(cells) {
  const tr = document.createElement("tr");
  for (const c of cells) {
    const td = document.createElement("td");
    if (c instanceof Node) td.appendChild(c);
    else td.textContent = c === null || c === undefined ? "–" : String(c);
    tr.appendChild(td);
  }
  return tr;
}

function fill(id, rows, emptyId) {
  const body = document.querySelector(`#${id} tbody`);
  body.replaceChildren(...rows);
  if (emptyId) document.getElementById(emptyId).hidden = rows.length > 0;
}

function button(label, action) {
  const b = document.createElement("button");
  b.textContent = label;
  b.addEventListener("click", async () => {
    try {
      await action();
      refresh();
    } catch (e) {
      say(e.message, true);
    }
  });
  return b;
}

const time = (iso) => (iso ? new Date(iso).toLocaleTimeString() : null);
const zoneName = (id) => {
  const z = state.zones.find((z) => z.id === id);
  return z ? `${id} ${z.name}` : String(id);
};

function renderSummary(s) {
  const t = s.tasks;
  const waiting = t.queued + t.announced + t.allocated;
  document.getElementById("summary").textContent =
    `${s.backend} backend, ${s.strategy} bids · robots ${s.robots.online}/${s.robots.total} ` +
    `online · tasks: ${waiting} waiting, ${t.running} running, ${t.done} done, ` +
    `${t.failed} failed · ${s.open_alerts} open alerts`;
}

function renderRobots(robots) {
  fill("robots", robots.map((r) => {
    const s = r.status;
    const what = !r.online ? "offline" : `${s.state}${s.action !== "none" ? " / " + s.action : ""}`;
    return row([
      `${r.id} ${r.name}`,
      what,
      s ? `${Math.round(s.charge)} %${s.charging ? " ⚡" : ""}` : null,
      r.running,
      r.tasks.length ? r.tasks.join(", ") : "",
      r.last_error || (s && s.error) || "",
    ]);
  }));
}

function renderTasks(tasks) {
  const recent = tasks.slice(-40).reverse();
  fill("tasks", recent.map((t) => {
    const open = !["done", "failed", "cancelled"].includes(t.state);
    const tr = row([
      t.id, zoneName(t.zone), t.state, t.robot, t.priority, time(t.deadline), t.origin, t.note,
      open ? button("cancel", () => change("DELETE", `tasks/${t.id}`)) : "",
    ]);
    tr.className = "task-" + t.state;
    return tr;
  }));
}

function renderAlerts(alerts) {
  fill("alerts", alerts.map((a) => row([
    a.id, time(a.at), a.allergen, a.sensor, a.robot, a.zone === null ? null : zoneName(a.zone),
    a.task, button("acknowledge", () => change("POST", `alerts/${a.id}/ack`, {})),
  ])), "alerts-empty");
  document.getElementById("alerts-panel").classList.toggle("alarm", alerts.length > 0);
}

function renderSensors(sensors) {
  fill("sensors", sensors.map((s) => row([s.id, s.link, s.scans, s.hits, s.rejected, s.errors])),
    "sensors-empty");
}

function renderAuctions(auctions) {
  fill("auctions", auctions.slice(-10).reverse().map((a) => row([
    a.id, a.task, a.manager,
    a.bids.map((b) => `${b.robot}: ${b.bid === null ? "refused" : Math.round(b.bid)}`).join("  "),
    a.winner === null ? "nobody" : a.winner,
  ])));
}

function renderZoneChoice() {
  const select = document.getElementById("task-zone");
  const chosen = select.value;
  select.replaceChildren(...state.zones.map((z) => {
    const o = document.createElement("option");
    o.value = z.id;
    o.textContent = `${z.id} ${z.name}`;
    return o;
  }));
  if (chosen) select.value = chosen;
}

function drawMap() {
  const canvas = document.getElementById("map");
  const m = state.map;
  if (!m) return;
  const cell = Math.max(4, Math.floor(Math.min(600 / m.width, 400 / m.height)));
  canvas.width = m.width * cell;
  canvas.height = m.height * cell;
  const g = canvas.getContext("2d");
  g.fillStyle = "#f4f6f8";
  g.fillRect(0, 0, canvas.width, canvas.height);
  m.rows.forEach((line, y) => {
    for (let x = 0; x < line.length; ++x) {
      if (line[x] === "O") {
        g.fillStyle = "#4a5560";
        g.fillRect(x * cell, y * cell, cell, cell);
      }
    }
  });
  const busy = new Set(state.tasks.filter((t) => t.state === "running").map((t) => t.zone));
  const spilled = new Set(state.alerts.map((a) => a.zone));
  for (const z of state.zones) {
    const [x0, y0, x1, y1] = z.rect;
    const w = (x1 - x0) * cell, h = (y1 - y0) * cell;
    if (busy.has(z.id)) {
      g.fillStyle = "rgba(40, 120, 220, 0.25)";
      g.fillRect(x0 * cell, y0 * cell, w, h);
    }
    g.strokeStyle = spilled.has(z.id) ? "#d0302f" : "#2878dc";
    g.lineWidth = spilled.has(z.id) ? 3 : 1;
    g.strokeRect(x0 * cell + 0.5, y0 * cell + 0.5, w - 1, h - 1);
    g.fillStyle = "#1d3f66";
    g.font = `${Math.max(10, cell * 1.5)}px sans-serif`;
    g.fillText(String(z.id), x0 * cell + 3, y0 * cell + Math.max(10, cell * 1.5));
  }
  for (const b of m.bases) {
    g.fillStyle = "#1f9d55";
    g.fillRect(b.x * cell, b.y * cell, cell, cell);
    g.fillStyle = "#000";
    g.fillText(String(b.robot), (b.x + 1) * cell + 2, (b.y + 1) * cell);
  }
}

let refreshing = false, again = false;
async function refresh() {
  if (refreshing) { again = true; return; }
  refreshing = true;
  try {
    const [status, robots, zones, tasks, alerts, auctions, sensors] = await Promise.all([
      getJson("status"), getJson("robots"), getJson("zones"), getJson("tasks"),
      getJson("alerts?open=true"), getJson("auctions"), getJson("sensors"),
    ]);
    Object.assign(state, { zones, tasks, alerts, robots });
    renderSummary(status);
    renderZoneChoice();
    renderRobots(robots);
    renderTasks(tasks);
    renderAlerts(alerts);
    renderAuctions(auctions);
    renderSensors(sensors);
    drawMap();
    document.body.dataset.loaded = "true";
  } catch (e) {
    document.getElementById("summary").textContent = "robocleand unreachable: " + e.message;
  } finally {
    refreshing = false;
    if (again) { again = false; refresh(); }
  }
}

function listen() {
  const live = document.getElementById("live");
  const events = new EventSource(api("events"));
  events.onopen = () => { live.textContent = "live"; live.className = "pill on"; };
  events.onerror = () => { live.textContent = "reconnecting"; live.className = "pill off"; };
  for (const kind of ["task", "auction", "alert", "zones", "reload", "started"]) {
    events.addEventListener(kind, () => refresh());
  }
}

document.getElementById("add-task").addEventListener("submit", async (e) => {
  e.preventDefault();
  const phrase = document.getElementById("task-phrase").value.trim();
  try {
    const t = phrase
      ? await change("POST", "speech", { phrase })
      : await change("POST", "tasks", {
        zone: Number(document.getElementById("task-zone").value),
        priority: Number(document.getElementById("task-priority").value),
        within: document.getElementById("task-within").value,
      });
    say(phrase ? t.reply : `task ${t.id} added for zone ${zoneName(t.zone)}`, phrase && !t.understood);
    document.getElementById("task-phrase").value = "";
    refresh();
  } catch (err) {
    say(err.message, true);
  }
});

document.getElementById("token-form").addEventListener("submit", (e) => {
  e.preventDefault();
  sessionStorage.setItem("roboclean-token", document.getElementById("token").value.trim());
  document.getElementById("token").value = "";
  say("token set for this browser tab");
});

getJson("map").then((m) => { state.map = m; drawMap(); }).catch(() => {});
// Subscribe once the first picture is drawn; every event redraws from the API.
refresh().then(listen);
setInterval(refresh, 5000);
