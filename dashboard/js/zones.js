// The zones panel: every zone with its rectangle (x0 y0 x1 y1, cells, x1/y1 exclusive, as the
// API has it) and aliases; add one by drawing a rectangle on the floor (mouse, pen or touch:
// pointer events, snapped to cells), edit its name, aliases or rectangle by numbers, delete it
// after a confirmation. The rectangle being drawn is an overlay over the floor canvas, so the
// floor's own redraws never erase it.
import { change } from "./api.js";
import { button, fill, hooks, row, say } from "./dom.js";
import { state } from "./state.js";

const $ = (id) => document.getElementById(id);
let drawing = false;  // the "draw a zone" mode is on
let drag = null;      // {x, y, pointerId} of the cell where the pointer went down

// The cell under a pointer event, from the canvas's size on screen and the map's size.
function cellAt(canvas, e) {
  const m = state.map;
  const box = canvas.getBoundingClientRect();
  const x = Math.floor(((e.clientX - box.left) / box.width) * m.width);
  const y = Math.floor(((e.clientY - box.top) / box.height) * m.height);
  return { x: Math.min(m.width - 1, Math.max(0, x)), y: Math.min(m.height - 1, Math.max(0, y)) };
}

// The rectangle covering both cells, x1/y1 exclusive.
const span = (a, b) => [Math.min(a.x, b.x), Math.min(a.y, b.y),
  Math.max(a.x, b.x) + 1, Math.max(a.y, b.y) + 1];

function overlay() {
  let o = $("zone-draft");
  if (!o) {
    o = document.createElement("div");
    o.id = "zone-draft";
    o.hidden = true;
    const canvas = $("map");
    canvas.parentElement.classList.add("floor-host");
    canvas.insertAdjacentElement("afterend", o);
  }
  return o;
}

// Shows @p rect over the canvas (null: hides it).
function showDraft(rect) {
  const o = overlay();
  const canvas = $("map");
  if (!rect || !state.map) { o.hidden = true; return; }
  const sx = canvas.offsetWidth / state.map.width, sy = canvas.offsetHeight / state.map.height;
  Object.assign(o.style, {
    left: `${canvas.offsetLeft + rect[0] * sx}px`, top: `${canvas.offsetTop + rect[1] * sy}px`,
    width: `${(rect[2] - rect[0]) * sx}px`, height: `${(rect[3] - rect[1]) * sy}px`,
  });
  o.hidden = false;
}

function setDrawing(on) {
  drawing = on;
  $("map").classList.toggle("drawing", on);
  $("zone-draw").setAttribute("aria-pressed", String(on));
  $("zone-draw").textContent = on ? "Drawing: drag on the floor" : "Draw a zone";
  if (!on) drag = null;
}

function rectInputs() {
  return ["zone-x0", "zone-y0", "zone-x1", "zone-y1"].map((id) => $(id));
}

// Opens the form for a new zone (@p zone without id) or for editing one.
function openForm(zone) {
  const form = $("zone-form");
  form.hidden = false;
  form.dataset.id = zone.id === undefined ? "" : String(zone.id);
  $("zone-form-title").textContent = zone.id === undefined ? "New zone" : `Zone ${zone.id}`;
  $("zone-name").value = zone.name || "";
  $("zone-aliases").value = (zone.aliases || []).join("; ");
  rectInputs().forEach((input, i) => { input.value = zone.rect[i]; });
  showDraft(zone.rect);
  $("zone-name").focus();
}

function closeForm() {
  $("zone-form").hidden = true;
  showDraft(null);
}

function formRect() {
  return rectInputs().map((input) => Number(input.value));
}

async function saveForm(e) {
  e.preventDefault();
  const id = $("zone-form").dataset.id;
  const body = {
    name: $("zone-name").value.trim(),
    aliases: $("zone-aliases").value.split(";").map((a) => a.trim()).filter((a) => a),
    rect: formRect(),
  };
  try {
    const z = id ? await change("PUT", `zones/${id}`, body) : await change("POST", "zones", body);
    say(`zone ${z.id} ${id ? "changed" : "added"}: ${z.name}`);
    closeForm();
    hooks.changed();
  } catch (err) {
    say(err.message, true);
  }
}

// A delete button that asks first, in place (no modal dialog: touch- and keyboard-friendly);
// the question survives the redraws the event stream causes.
let confirming = null;  // the id of the zone whose deletion waits for "yes"
function deleteButton(z) {
  const cell = document.createElement("span");
  if (confirming !== z.id) {
    const ask = document.createElement("button");
    ask.type = "button";
    ask.textContent = "delete";
    ask.addEventListener("click", () => { confirming = z.id; hooks.changed(); });
    cell.appendChild(ask);
    return cell;
  }
  const yes = button(`delete zone ${z.id}?`, () => {
    confirming = null;
    return change("DELETE", `zones/${z.id}`);
  });
  yes.classList.add("danger");
  const no = document.createElement("button");
  no.type = "button";
  no.textContent = "keep";
  no.addEventListener("click", () => { confirming = null; hooks.changed(); });
  cell.append(yes, no);
  return cell;
}

export function renderZones(zones) {
  fill("zones", zones.map((z) => {
    const edit = document.createElement("button");
    edit.type = "button";
    edit.textContent = "edit";
    edit.addEventListener("click", () => openForm(z));
    const actions = document.createElement("span");
    actions.append(edit, deleteButton(z));
    const tr = row([z.id, z.name, z.rect.join(" "), z.aliases.join("; "), actions]);
    tr.dataset.zone = z.id;
    return tr;
  }), "zones-empty");
}

export function initZones() {
  const canvas = $("map");
  $("zone-draw").addEventListener("click", () => setDrawing(!drawing));
  // Without a pointer (keyboard, screen reader): the same form, rectangle typed in.
  $("zone-numbers").addEventListener("click", () => {
    setDrawing(false);
    openForm({ rect: [0, 0, 1, 1], name: "", aliases: [] });
  });
  canvas.addEventListener("pointerdown", (e) => {
    if (!drawing || !state.map || !e.isPrimary) return;
    e.preventDefault();
    const c = cellAt(canvas, e);
    drag = { ...c, pointerId: e.pointerId };
    canvas.setPointerCapture?.(e.pointerId);
    showDraft(span(c, c));
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag || e.pointerId !== drag.pointerId) return;
    showDraft(span(drag, cellAt(canvas, e)));
  });
  const finish = (e) => {
    if (!drag || e.pointerId !== drag.pointerId) return;
    const rect = span(drag, cellAt(canvas, e));
    setDrawing(false);
    openForm({ rect, name: "", aliases: [] });
  };
  canvas.addEventListener("pointerup", finish);
  canvas.addEventListener("pointercancel", () => { drag = null; showDraft(null); });
  for (const input of rectInputs()) input.addEventListener("input", () => showDraft(formRect()));
  $("zone-form").addEventListener("submit", saveForm);
  $("zone-cancel").addEventListener("click", closeForm);
  document.addEventListener("keydown", (e) => {
    if (e.key === "Escape" && drawing) setDrawing(false);
  });
}
