// The control API on the same origin. Reads need nothing; changes carry the operator's bearer
// token, kept for this browser tab only.

export const apiPath = (path) => "/api/v1/" + path;

export function token() {
  return sessionStorage.getItem("roboclean-token") || "";
}

export function setToken(value) {
  sessionStorage.setItem("roboclean-token", value);
}

export async function getJson(path) {
  const r = await fetch(apiPath(path), { cache: "no-store" });
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
  return r.json();
}

export async function change(method, path, body) {
  const headers = { Authorization: "Bearer " + token() };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  const r = await fetch(apiPath(path), {
    method,
    headers,
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await r.text();
  let reply = {};
  try { reply = text ? JSON.parse(text) : {}; } catch (_) { reply = { error: text }; }
  if (!r.ok) throw new Error(reply.error || `HTTP ${r.status}`);
  return reply;
}
