// The hygiene record: links that download the export for a chosen window (the API's
// /api/v1/record, one page of up to 10,000 records; `roboclean record export` fetches every page).
import { apiPath } from "./api.js";

const day = (d) => d.toISOString().slice(0, 10);

function update() {
  const from = document.getElementById("record-from").value;
  const to = document.getElementById("record-to").value;
  // `to` is inclusive on the page: the record runs to the end of that day.
  const end = to ? day(new Date(Date.parse(to) + 86400000)) : "";
  for (const format of ["csv", "json"]) {
    const q = new URLSearchParams({ format, limit: "10000" });
    if (from) q.set("from", from);
    if (end) q.set("to", end);
    const a = document.getElementById(`record-${format}`);
    a.href = apiPath("record?" + q.toString());
    a.download = `hygiene-record-${from || "last-7-days"}.${format}`;
  }
}

export function initRecord() {
  const now = new Date();
  document.getElementById("record-from").value = day(new Date(now - 6 * 86400000));
  document.getElementById("record-to").value = day(now);
  for (const id of ["record-from", "record-to"]) {
    document.getElementById(id).addEventListener("change", update);
  }
  update();
}
