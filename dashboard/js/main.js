// RoboClean dashboard: reads the control API, redraws on every server-sent event (and every few
// seconds in case the stream is down), and sends changes with the operator's bearer token.
import { apiPath, change, getJson, setToken } from "./api.js";
import { hooks, say } from "./dom.js";
import { renderAlerts } from "./alerts.js";
import {
  renderAuctions, renderRobotPanel, renderRobots, renderSensors, renderSummary,
} from "./fleet_panels.js";
import {
  cellAt, drawFloor, floorHooks, onFloorEvent, refreshFloor, robotNear, selectRobot,
} from "./floor.js";
import { state, zoneName } from "./state.js";
import { refreshHistory, renderHistory, renderTasks, renderZoneChoice } from "./tasks.js";
import { initRecord } from "./record.js";
import { initZones, renderZones } from "./zones.js";

let refreshing = false, again = false;
async function refresh() {
  if (refreshing) { again = true; return; }
  refreshing = true;
  try {
    const [status, robots, zones, tasks, alerts, auctions, sensors] = await Promise.all([
      getJson("status"), getJson("robots"), getJson("zones"), getJson("tasks?state=unfinished"),
      getJson("alerts?open=true"), getJson("auctions"), getJson("sensors"),
    ]);
    Object.assign(state, { zones, tasks, alerts, robots });
    renderSummary(status);
    renderZoneChoice();
    renderZones(zones);
    renderRobots(robots);
    renderTasks(tasks);
    refreshHistory();
    renderAlerts(alerts);
    renderAuctions(auctions);
    renderSensors(sensors);
    drawFloor();
    document.body.dataset.loaded = "true";
  } catch (e) {
    document.getElementById("summary").textContent = "robocleand unreachable: " + e.message;
  } finally {
    refreshing = false;
    if (again) { again = false; refresh(); }
  }
}
hooks.changed = refresh;
floorHooks.selected = () => { renderRobots(state.robots); renderRobotPanel(); };

let robotRefresh = 0;
function listen() {
  const live = document.getElementById("live");
  const events = new EventSource(apiPath("events"));
  events.onopen = () => { live.textContent = "live"; live.className = "pill on"; };
  events.onerror = () => { live.textContent = "reconnecting"; live.className = "pill off"; };
  for (const kind of ["task", "auction", "alert", "zones", "reload", "started",
    "robot_command", "deadline"]) {
    events.addEventListener(kind, () => refresh());
  }
  // Robots change with every poll: redraw at most twice a second for them.
  events.addEventListener("robot", () => {
    if (robotRefresh) return;
    robotRefresh = setTimeout(() => { robotRefresh = 0; refresh(); }, 500);
  });
  events.addEventListener("floor", (e) => {
    try { onFloorEvent(JSON.parse(e.data)); } catch (_) { /* a torn event: the next one */ }
  });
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
    say(phrase ? t.reply : `task ${t.id} added for zone ${zoneName(t.zone)}`,
      phrase && !t.understood);
    document.getElementById("task-phrase").value = "";
    refresh();
  } catch (err) {
    say(err.message, true);
  }
});

document.getElementById("token-form").addEventListener("submit", (e) => {
  e.preventDefault();
  setToken(document.getElementById("token").value.trim());
  document.getElementById("token").value = "";
  say("token set for this browser tab");
});

// A click or tap near a robot selects it; its route and commands show.
document.getElementById("map").addEventListener("click", (e) => {
  const id = robotNear(cellAt(e));
  if (id !== null) selectRobot(id);
});

getJson("map").then((m) => { state.map = m; drawFloor(); refreshFloor().catch(() => {}); })
  .catch(() => {});
initZones();
initRecord();
// Subscribe once the first picture is drawn; every event redraws from the API.
refresh().then(listen).catch(() => {});
setInterval(refresh, 5000);
setInterval(() => refreshFloor().catch(() => {}), 2000);
window.addEventListener("resize", () => drawFloor());
