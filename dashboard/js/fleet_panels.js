// The summary line, the robots table, the selected robot's panel with its commands, the
// sensors and auctions tables.
import { change } from "./api.js";
import { button, fill, row, say } from "./dom.js";
import { selectRobot, selectedRobot } from "./floor.js";
import { state } from "./state.js";

export function renderSummary(s) {
  const t = s.tasks;
  const waiting = t.queued + t.announced + t.allocated;
  document.getElementById("summary").textContent =
    `${s.backend} backend, ${s.strategy} bids · robots ${s.robots.online}/${s.robots.total} ` +
    `online · tasks: ${waiting} waiting, ${t.running} running, ${t.done} done, ` +
    `${t.failed} failed · ${s.open_alerts} open alerts`;
}

// What a robot is doing, in a few words.
export function robotState(r) {
  const s = r.status;
  if (!r.online) return "offline";
  if (!r.in_service) return "out of service";
  let what = s ? `${s.state}${s.action !== "none" ? " / " + s.action : ""}` : "–";
  if (r.held) what += " (held)";
  return what;
}

function lastError(r) {
  if (!r.last_error) return (r.status && r.status.error) || "";
  const at = r.last_error_at ? new Date(r.last_error_at).toLocaleTimeString() : "";
  return at ? `${r.last_error} (${at})` : r.last_error;
}

export function renderRobots(robots) {
  fill("robots", robots.map((r) => {
    const s = r.status;
    const name = document.createElement("button");
    name.type = "button";
    name.className = "link";
    name.textContent = `${r.id} ${r.name}`;
    name.title = "select on the floor";
    name.addEventListener("click", () => selectRobot(r.id));
    const tr = row([
      name,
      robotState(r),
      s ? `${Math.round(s.charge)} %${s.charging ? " ⚡" : ""}` : null,
      r.running,
      r.tasks.length ? r.tasks.join(", ") : "",
      lastError(r),
    ]);
    tr.className = (r.online ? "" : "robot-offline ") + (r.id === selectedRobot() ? "selected" : "");
    return tr;
  }));
  renderRobotPanel();
}

const COMMANDS = [
  ["pause", "pause"], ["resume", "resume"], ["stop", "stop"], ["send_to_base", "send home"],
  ["find_me", "find me"], ["bin_emptied", "bin emptied"],
];

// The selected robot: what it does, and buttons for every command.
export function renderRobotPanel() {
  const id = selectedRobot();
  const panel = document.getElementById("robot-panel");
  const r = state.robots.find((x) => x.id === id);
  panel.hidden = !r;
  if (!r) return;
  const s = r.status;
  const task = r.running !== null ? state.tasks.find((t) => t.id === r.running) : null;
  document.getElementById("robot-panel-text").textContent =
    `Robot ${r.id} ${r.name}: ${robotState(r)}` +
    (s ? `, battery ${Math.round(s.charge)} %` : "") +
    (task ? `; cleaning zone ${task.zone} for task ${task.id}` : "; no task running") +
    (r.tasks.length > (task ? 1 : 0) ? `; queue ${r.tasks.join(", ")}` : "");
  const buttons = COMMANDS.map(([command, label]) => commandButton(r, command, label));
  buttons.push(r.in_service
    ? commandButton(r, "out_of_service", "take out of service")
    : commandButton(r, "return_to_service", "return to service"));
  document.getElementById("robot-commands").replaceChildren(...buttons);
}

function commandButton(r, command, label) {
  const b = button(label, async () => {
    await change("POST", `robots/${r.id}/commands`, { command });
    say(`robot ${r.id}: ${label} done`);
  }, `${label}: robot ${r.id}`);
  b.dataset.command = command;
  return b;
}

export function renderSensors(sensors) {
  fill("sensors", sensors.map((s) => {
    const warming = s.warming_up
      ? ` · lamp warming up, ${Math.ceil((s.warm_up_remaining_ms || 0) / 1000)} s left` : "";
    return row([s.id, s.link + warming, s.scans, s.hits, s.rejected, s.errors]);
  }), "sensors-empty");
}

export function renderAuctions(auctions) {
  fill("auctions", auctions.slice(-10).reverse().map((a) => row([
    a.id, a.task, a.manager,
    a.bids.map((b) => `${b.robot}: ${b.bid === null ? "refused" : Math.round(b.bid)}`).join("  "),
    winnerText(a),
  ])));
}

// A re-auction names who held the task; an exchange also the task given back in return.
function winnerText(a) {
  if (a.winner === null) return "nobody";
  if (a.exchanged_for != null) {
    return `${a.winner} (swapped: robot ${a.held_by} takes task ${a.exchanged_for})`;
  }
  if (a.held_by == null) return a.winner;
  return a.winner === a.held_by ? `${a.winner} (kept)` : `${a.winner} (moved from ${a.held_by})`;
}
