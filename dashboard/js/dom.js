// Small DOM helpers. Text from the API is only ever set as textContent, never parsed as HTML.

// What runs after a change made from the page (main.js sets it to a refresh).
export const hooks = { changed: () => {} };

export function say(text, bad) {
  const m = document.getElementById("message");
  m.textContent = text;
  m.className = bad ? "bad" : "good";
}

// A table row from cell values; a value that is a Node is inserted as is.
export function row(cells) {
  const tr = document.createElement("tr");
  for (const c of cells) {
    const td = document.createElement("td");
    if (c instanceof Node) td.appendChild(c);
    else td.textContent = c === null || c === undefined ? "–" : String(c);
    tr.appendChild(td);
  }
  return tr;
}

export function fill(id, rows, emptyId) {
  const body = document.querySelector(`#${id} tbody`);
  body.replaceChildren(...rows);
  if (emptyId) document.getElementById(emptyId).hidden = rows.length > 0;
}

// A button that runs @p action, then reports its error or refreshes the page.
export function button(label, action, title) {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = label;
  if (title) b.title = title;
  b.addEventListener("click", async () => {
    try {
      await action();
      hooks.changed();
    } catch (e) {
      say(e.message, true);
    }
  });
  return b;
}

export const time = (iso) => (iso ? new Date(iso).toLocaleTimeString() : null);
