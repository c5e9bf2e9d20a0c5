// The live factory floor on a canvas. Three layers: the map (obstacles, bases, zones) drawn once
// per change; the cells (recently cleaned, dirt, allergen spills) drawn one pixel per cell and
// scaled; and the robots with the selected robot's way ahead, drawn every animation frame while
// they move between two positions (the "floor" event, twice a second). Real robots report no
// position: they are drawn on their base when docked, in their zone when cleaning one.
import { getJson } from "./api.js";
import { state } from "./state.js";

const MOVE_MS = 450;  // a robot glides to its new cell in a little less than one event period
const floor = {
  cell: 0, data: null, mapKey: "", mapLayer: null, cellsLayer: null,
  robots: new Map(),  // id -> {x, y, fromX, fromY, at, phase, zone, beeping}
  selected: null, route: null, frame: 0,
};
// Frame times, for the browser test and anyone curious: window.floorStats().
const stats = { frames: 0, drawMs: [] };
window.floorStats = () => {
  const d = [...stats.drawMs].sort((a, b) => a - b);
  const pick = (q) => (d.length ? d[Math.min(d.length - 1, Math.floor(q * d.length))] : 0);
  return { frames: stats.frames, mean_ms: d.reduce((a, b) => a + b, 0) / (d.length || 1),
    p50_ms: pick(0.5), p95_ms: pick(0.95), max_ms: d.length ? d[d.length - 1] : 0 };
};
export const floorHooks = { selected: () => {} };

function canvas() { return document.getElementById("map"); }

function layout() {
  const m = state.map;
  const c = canvas();
  const room = Math.max(300, c.parentElement.clientWidth - 4);
  const cell = Math.max(2, Math.floor(Math.min(room / m.width, 640 / m.height)));
  if (cell !== floor.cell || c.width !== m.width * cell) {
    floor.cell = cell;
    c.width = m.width * cell;
    c.height = m.height * cell;
    floor.mapKey = "";
  }
}

function drawMapLayer() {
  const m = state.map, cell = floor.cell;
  const key = `${cell}|${JSON.stringify(state.zones.map((z) => [z.id, z.rect]))}|` +
    JSON.stringify(state.alerts.map((a) => a.zone)) + "|" +
    JSON.stringify(state.tasks.filter((t) => t.state === "running").map((t) => t.zone));
  if (key === floor.mapKey) return;
  floor.mapKey = key;
  const layer = floor.mapLayer || document.createElement("canvas");
  floor.mapLayer = layer;
  layer.width = m.width * cell;
  layer.height = m.height * cell;
  const g = layer.getContext("2d");
  g.fillStyle = "#f4f6f8";
  g.fillRect(0, 0, layer.width, layer.height);
  g.fillStyle = "#4a5560";
  m.rows.forEach((line, y) => {
    for (let x = 0; x < line.length; ++x) {
      if (line[x] === "O") g.fillRect(x * cell, y * cell, cell, cell);
    }
  });
  const busy = new Set(state.tasks.filter((t) => t.state === "running").map((t) => t.zone));
  const spilled = new Set(state.alerts.map((a) => a.zone));
  const font = Math.max(10, Math.min(16, cell * 1.5));
  g.font = `${font}px sans-serif`;
  for (const z of state.zones) {
    const [x0, y0, x1, y1] = z.rect;
    const w = (x1 - x0) * cell, h = (y1 - y0) * cell;
    if (busy.has(z.id)) {
      g.fillStyle = "rgba(40, 120, 220, 0.12)";
      g.fillRect(x0 * cell, y0 * cell, w, h);
    }
    g.strokeStyle = spilled.has(z.id) ? "#d0302f" : "#2878dc";
    g.lineWidth = spilled.has(z.id) ? 3 : 1;
    g.strokeRect(x0 * cell + 0.5, y0 * cell + 0.5, w - 1, h - 1);
    g.fillStyle = "#1d3f66";
    g.fillText(String(z.id), x0 * cell + 3, y0 * cell + font);
  }
  for (const b of m.bases) {
    g.fillStyle = "#e0b000";  // bases in yellow, as in the paper's floor view
    g.fillRect(b.x * cell, b.y * cell, cell, cell);
  }
}

// Cleaned cells (pale green), dirt (green, darker with more dust) and spills (red), one pixel
// per cell; drawImage scales it up without smoothing.
function drawCellsLayer() {
  const d = floor.data;
  if (!d || !d.exact) { floor.cellsLayer = null; return; }
  const layer = floor.cellsLayer || document.createElement("canvas");
  floor.cellsLayer = layer;
  layer.width = d.width;
  layer.height = d.height;
  const g = layer.getContext("2d");
  const img = g.createImageData(d.width, d.height);
  const px = img.data;
  const bits = atob(d.cleaned);
  for (let i = 0, n = d.width * d.height; i < n; ++i) {
    if (bits.charCodeAt(i >> 3) & (1 << (i & 7))) {
      px.set([190, 235, 200, 255], i * 4);
    }
  }
  for (const [i, units] of d.dirt) {
    const a = Math.min(255, 90 + units * 30);
    px.set([40, 150, 60, a], i * 4);
  }
  for (const [i] of d.spills) px.set([208, 48, 47, 255], i * 4);
  g.putImageData(img, 0, 0);
}

// Where a robot is drawn: its exact cell on the simulator, else what its state tells.
function placeFromState(r) {
  const s = r.status;
  if (!s) return null;
  if (s.docked) {
    const b = state.map.bases.find((b) => b.robot === r.id);
    return b ? { x: b.x, y: b.y } : null;
  }
  const z = s.zone !== null && s.zone !== undefined ? state.zones.find((z) => z.id === s.zone) : null;
  return z ? { x: (z.rect[0] + z.rect[2] - 1) / 2, y: (z.rect[1] + z.rect[3] - 1) / 2 } : null;
}

function moveRobots(spots) {
  const now = performance.now();
  for (const s of spots) {
    const r = floor.robots.get(s.id);
    if (!r) {
      floor.robots.set(s.id, { ...s, fromX: s.x, fromY: s.y, at: now });
    } else {
      const [x, y] = position(r, now);
      Object.assign(r, s, { fromX: x, fromY: y, at: now });
    }
  }
  animate();
}

function position(r, now) {
  const t = Math.min(1, (now - r.at) / MOVE_MS);
  return [r.fromX + (r.x - r.fromX) * t, r.fromY + (r.y - r.fromY) * t];
}

function drawFrame() {
  floor.frame = 0;
  const c = canvas(), cell = floor.cell;
  if (!state.map || !floor.mapLayer) return;
  const t0 = performance.now();
  const g = c.getContext("2d");
  g.imageSmoothingEnabled = false;
  g.drawImage(floor.mapLayer, 0, 0);
  if (floor.cellsLayer) g.drawImage(floor.cellsLayer, 0, 0, c.width, c.height);
  if (floor.route && floor.route.cells.length > 1) {
    g.strokeStyle = "rgba(29, 63, 102, 0.7)";
    g.lineWidth = Math.max(1, cell / 3);
    g.beginPath();
    floor.route.cells.forEach(([x, y], i) => {
      const px = (x + 0.5) * cell, py = (y + 0.5) * cell;
      if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
    });
    g.stroke();
  }
  let moving = false;
  const radius = Math.max(2.5, cell * 0.6);
  const exact = floor.data && floor.data.exact;
  const drawn = exact ? [...floor.robots.values()] : state.robots.map((r) => {
    const p = placeFromState(r);
    return p ? { id: r.id, x: p.x, y: p.y, fromX: p.x, fromY: p.y, at: 0 } : null;
  }).filter(Boolean);
  for (const r of drawn) {
    const [x, y] = position(r, t0);
    if (x !== r.x || y !== r.y) moving = true;
    g.beginPath();
    g.arc((x + 0.5) * cell, (y + 0.5) * cell, radius, 0, 2 * Math.PI);
    g.fillStyle = r.id === floor.selected ? "#0b2a57" : "#2878dc";  // robots in blue
    g.fill();
    if (r.id === floor.selected || r.beeping) {
      g.strokeStyle = r.beeping ? "#e0b000" : "#0b2a57";
      g.lineWidth = 2;
      g.beginPath();
      g.arc((x + 0.5) * cell, (y + 0.5) * cell, radius + 3, 0, 2 * Math.PI);
      g.stroke();
    }
    if (cell >= 6) {
      g.fillStyle = "#fff";
      g.font = `${Math.round(radius * 1.2)}px sans-serif`;
      g.textAlign = "center";
      g.textBaseline = "middle";
      g.fillText(String(r.id), (x + 0.5) * cell, (y + 0.5) * cell + 0.5);
      g.textAlign = "start";
      g.textBaseline = "alphabetic";
    }
  }
  stats.frames += 1;
  stats.drawMs.push(performance.now() - t0);
  if (stats.drawMs.length > 600) stats.drawMs.shift();
  if (moving) animate();
}

function animate() {
  if (!floor.frame) floor.frame = requestAnimationFrame(drawFrame);
}

// Redraws everything from `state` (after a refresh of the API).
export function drawFloor() {
  if (!state.map) return;
  layout();
  drawMapLayer();
  animate();
}

// Reads the floor's cells (and the selected robot's way ahead) again.
export async function refreshFloor() {
  if (!state.map) return;
  const query = floor.selected !== null ? `?route=${floor.selected}` : "";
  const d = await getJson("floor" + query);
  floor.data = d;
  floor.route = d.route || null;
  if (d.exact) moveRobots(d.robots);
  drawCellsLayer();
  drawFloor();
}

// A "floor" event: the robots' new cells.
export function onFloorEvent(data) {
  if (data && Array.isArray(data.robots)) moveRobots(data.robots);
}

export function selectRobot(id) {
  floor.selected = id;
  floorHooks.selected(id);
  refreshFloor().catch(() => {});
}
export const selectedRobot = () => floor.selected;

// The cell under a pointer event.
export function cellAt(event) {
  const c = canvas();
  const box = c.getBoundingClientRect();
  const scale = c.width / box.width;
  return { x: Math.floor(((event.clientX - box.left) * scale) / floor.cell),
    y: Math.floor(((event.clientY - box.top) * scale) / floor.cell) };
}

// The robot drawn nearest to a cell, within two cells.
export function robotNear(cell) {
  let best = null, bestD = 2.5;
  const list = floor.data && floor.data.exact ? [...floor.robots.values()]
    : state.robots.map((r) => ({ id: r.id, ...(placeFromState(r) || { x: -99, y: -99 }) }));
  for (const r of list) {
    const d = Math.hypot(r.x - cell.x, r.y - cell.y);
    if (d < bestD) { best = r.id; bestD = d; }
  }
  return best;
}
