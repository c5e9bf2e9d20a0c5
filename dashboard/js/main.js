// RoboClean dashboard: reads the control API, redraws on every server-sent event (and every few
// seconds in case the stream is down), and sends changes with the operator's bearer token.
import { apiPath, change, getJson, setToken } from "./api.js";
import { hooks, say } from "./dom.js";
import { renderAlerts } from "./alerts.js";
import { renderAuctions, renderRobots, renderSensors, renderSummary } from "./fleet_panels.js";
import { drawFloor } from "./floor.js";
import { state, zoneName } from "./state.js";
import { renderTasks, renderZoneChoice } from "./tasks.js";
import { initRecord } from "./record.js";
import { initZones, renderZones } from "./zones.js";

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
    renderZones(zones);
    renderRobots(robots);
    renderTasks(tasks);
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

function listen() {
  const live = document.getElementById("live");
  const events = new EventSource(apiPath("events"));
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
    say(`task ${t.id} added for zone ${zoneName(t.zone)}`);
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

initZones();
initRecord();
getJson("map").then((m) => { state.map = m; drawFloor(); }).catch(() => {});
// Subscribe once the first picture is drawn; every event redraws from the API.
refresh().then(listen);
setInterval(refresh, 5000);
