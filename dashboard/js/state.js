// What the page last read from the API; every panel renders from it.
export const state = { zones: [], map: null, tasks: [], alerts: [], robots: [] };

export const zoneName = (id) => {
  const z = state.zones.find((z) => z.id === id);
  return z ? `${id} ${z.name}` : String(id);
};
