// Open allergen alerts: the panel turns red while there are any.
import { change } from "./api.js";
import { button, fill, row, time } from "./dom.js";
import { zoneName } from "./state.js";

export function renderAlerts(alerts) {
  fill("alerts", alerts.map((a) => row([
    a.id, time(a.at), a.allergen, a.sensor, a.robot, a.zone === null ? null : zoneName(a.zone),
    a.task, button("acknowledge", () => change("POST", `alerts/${a.id}/ack`, {})),
  ])), "alerts-empty");
  document.getElementById("alerts-panel").classList.toggle("alarm", alerts.length > 0);
}
