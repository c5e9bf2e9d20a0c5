// The summary line, robots, sensors and auctions tables.
import { fill, row } from "./dom.js";

export function renderSummary(s) {
  const t = s.tasks;
  const waiting = t.queued + t.announced + t.allocated;
  document.getElementById("summary").textContent =
    `${s.backend} backend, ${s.strategy} bids · robots ${s.robots.online}/${s.robots.total} ` +
    `online · tasks: ${waiting} waiting, ${t.running} running, ${t.done} done, ` +
    `${t.failed} failed · ${s.open_alerts} open alerts`;
}

export function renderRobots(robots) {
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

export function renderSensors(sensors) {
  fill("sensors", sensors.map((s) => row([s.id, s.link, s.scans, s.hits, s.rejected, s.errors])),
    "sensors-empty");
}

export function renderAuctions(auctions) {
  fill("auctions", auctions.slice(-10).reverse().map((a) => row([
    a.id, a.task, a.manager,
    a.bids.map((b) => `${b.robot}: ${b.bid === null ? "refused" : Math.round(b.bid)}`).join("  "),
    a.winner === null ? "nobody" : a.winner,
  ])));
}
