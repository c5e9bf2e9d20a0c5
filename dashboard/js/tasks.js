// The tasks table and the zone choice of the new-task form.
import { change } from "./api.js";
import { button, fill, row, time } from "./dom.js";
import { state, zoneName } from "./state.js";

export function renderTasks(tasks) {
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

export function renderZoneChoice() {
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
