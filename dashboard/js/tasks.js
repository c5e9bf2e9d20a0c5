// Open tasks (every one, with deadline flags; change or cancel those not started), the task
// history (filters and pages, from the store) and the zone choice of the new-task form.
import { change, getJson } from "./api.js";
import { button, fill, hooks, row, say, time } from "./dom.js";
import { state, zoneName } from "./state.js";

const NOT_STARTED = ["queued", "announced", "allocated"];
const PAGE = 50;
const history = { offset: 0, query: "" };

const when = (iso) => {
  if (!iso) return null;
  const d = new Date(iso);
  const today = new Date().toDateString() === d.toDateString();
  return today ? d.toLocaleTimeString() : d.toLocaleString();
};

export function renderTasks(tasks) {
  const open = tasks.filter((t) => !["done", "failed", "cancelled"].includes(t.state));
  const overdue = open.filter((t) => t.risk === "overdue").length;
  const atRisk = open.filter((t) => t.risk === "at_risk").length;
  const summary = document.getElementById("risk-summary");
  summary.textContent = [overdue ? `${overdue} overdue` : "", atRisk ? `${atRisk} at risk` : ""]
    .filter(Boolean).join(" · ");
  summary.className = "risk-summary" + (overdue ? " overdue" : atRisk ? " at_risk" : "");
  fill("tasks", open.map((t) => {
    const actions = document.createElement("span");
    actions.className = "actions";
    if (NOT_STARTED.includes(t.state)) {
      actions.appendChild(button("change", async () => openEditor(t), `change task ${t.id}`));
    }
    // Whether urgent work (an allergen spill) may suspend this task on its robot.
    actions.appendChild(t.interruptible === false
      ? button("may interrupt", () => change("PATCH", `tasks/${t.id}`, { interruptible: true }),
        `let urgent work suspend task ${t.id}`)
      : button("don't interrupt", () => change("PATCH", `tasks/${t.id}`, { interruptible: false }),
        `never suspend task ${t.id} for urgent work`));
    actions.appendChild(button("cancel", () => change("DELETE", `tasks/${t.id}`),
      `cancel task ${t.id}`));
    const deadline = document.createElement("span");
    deadline.textContent = when(t.deadline);
    if (t.risk && t.risk !== "none") {
      const flag = document.createElement("span");
      flag.className = "flag " + t.risk;
      flag.textContent = t.risk === "overdue" ? "overdue" : "at risk";
      deadline.append(" ", flag);
    }
    let stateText = t.state;
    if (t.state === "suspended") stateText += ` (${t.swept} cells done)`;
    if (t.interruptible === false) stateText += " · not interruptible";
    const tr = row([t.id, zoneName(t.zone), stateText, t.robot, t.priority, deadline, t.origin,
      t.note, actions]);
    tr.className = "task-" + t.state + (t.risk && t.risk !== "none" ? " risk-" + t.risk : "");
    return tr;
  }), "tasks-empty");
}

function openEditor(t) {
  const form = document.getElementById("task-edit");
  form.hidden = false;
  document.getElementById("edit-id").value = t.id;
  document.getElementById("edit-priority").value = t.priority;
  document.getElementById("edit-within").value = "";
  document.getElementById("edit-priority").focus();
}

document.getElementById("task-edit").addEventListener("submit", async (e) => {
  e.preventDefault();
  const id = document.getElementById("edit-id").value;
  const body = { priority: Number(document.getElementById("edit-priority").value) };
  const within = document.getElementById("edit-within").value.trim();
  if (within) body.within = within;
  try {
    const t = await change("PATCH", `tasks/${id}`, body);
    say(`task ${t.id}: priority ${t.priority}, deadline ${time(t.deadline)}; auctioned again`);
    document.getElementById("task-edit").hidden = true;
    hooks.changed();
  } catch (err) {
    say(err.message, true);
  }
});
document.getElementById("edit-close").addEventListener("click", () => {
  document.getElementById("task-edit").hidden = true;
});

export function renderZoneChoice() {
  for (const [id, withAny] of [["task-zone", false], ["history-zone", true]]) {
    const select = document.getElementById(id);
    const chosen = select.value;
    const options = state.zones.map((z) => {
      const o = document.createElement("option");
      o.value = z.id;
      o.textContent = `${z.id} ${z.name}`;
      return o;
    });
    if (withAny) {
      const any = document.createElement("option");
      any.value = "";
      any.textContent = "any";
      options.unshift(any);
    }
    select.replaceChildren(...options);
    if (chosen) select.value = chosen;
  }
}

function historyQuery() {
  const q = [];
  const v = (id) => document.getElementById(id).value.trim();
  if (v("history-from")) q.push("from=" + new Date(v("history-from")).toISOString().slice(0, 19) + "Z");
  if (v("history-to")) {
    const to = new Date(v("history-to"));
    to.setUTCDate(to.getUTCDate() + 1);  // the whole "to" day
    q.push("to=" + to.toISOString().slice(0, 19) + "Z");
  }
  for (const [key, id] of [["zone", "history-zone"], ["robot", "history-robot"],
    ["origin", "history-origin"], ["state", "history-state"]]) {
    if (v(id)) q.push(`${key}=${encodeURIComponent(v(id))}`);
  }
  return q.join("&");
}

// The first page follows the fleet live; an older page stays as it was read.
export function refreshHistory() {
  if (history.offset === 0) renderHistory().catch(() => {});
}

export async function renderHistory() {
  const query = (history.query ? history.query + "&" : "") +
    `limit=${PAGE + 1}&offset=${history.offset}`;
  const page = await getJson("tasks?" + query);
  // The API lists oldest first within the page of newest ones; show newest first.
  const shown = page.slice(-PAGE).reverse();
  const more = page.length > PAGE;
  fill("history", shown.map((t) => {
    const tr = row([t.id, zoneName(t.zone), t.state, t.robot, when(t.submitted), when(t.finished),
      t.origin, t.note]);
    tr.className = "task-" + t.state;
    return tr;
  }));
  document.getElementById("history-newer").disabled = history.offset === 0;
  document.getElementById("history-older").disabled = !more;
  document.getElementById("history-page").textContent = shown.length
    ? `${history.offset + 1}–${history.offset + shown.length}` : "no tasks";
}

document.getElementById("history-filter").addEventListener("submit", (e) => {
  e.preventDefault();
  history.query = historyQuery();
  history.offset = 0;
  renderHistory().catch((err) => say(err.message, true));
});
document.getElementById("history-older").addEventListener("click", () => {
  history.offset += PAGE;
  renderHistory().catch((err) => say(err.message, true));
});
document.getElementById("history-newer").addEventListener("click", () => {
  history.offset = Math.max(0, history.offset - PAGE);
  renderHistory().catch((err) => say(err.message, true));
});
