// The factory floor on a canvas: obstacles, bases and zones, zones being cleaned and spills.
import { state } from "./state.js";

export function drawFloor() {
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
