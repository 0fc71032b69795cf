// The metrics table beside the map: the plan and each compared baseline, one row each, with the
// colour its path is drawn in.
export const COLOURS = { astar_apf: "#1a5fd0", astar: "#e8710a", apf: "#9334e6", astar_smooth: "#188038" };
const $ = (id) => document.getElementById(id);

export const figure = (value, digits = 2) => (value === null || value === undefined ? "-" : Number(value).toFixed(digits));

export function metricsTable(result) {
  const rows = [[result.algorithm, result.status, result.metrics]];
  for (const [name, baseline] of Object.entries(result.baselines)) rows.push([name, baseline.status || (baseline.error ? baseline.error.code : "failed"), baseline.metrics]);
  const body = $("metrics").querySelector("tbody");
  body.replaceChildren(...rows.map(([name, status, m]) => {
    const row = document.createElement("tr");
    row.dataset.algorithm = name;
    // a run that stops short (apf in a local minimum) has no length or flight time to the goal
    const toGoal = (value, digits) => (status === "reached" ? figure(value, digits) : "-");
    const cells = m ? [toGoal(m.length_m), figure(m.min_clearance_m), figure(m.mean_clearance_m), m.waypoint_count, toGoal(m.flight_time_s, 1), figure(m.planning_ms, 1)] : ["-", "-", "-", "-", "-", "-"];
    row.innerHTML = `<td><span class="swatch" style="background:${COLOURS[name] || "#5f6368"}"></span>${name}</td><td>${status}</td>` + cells.map((c) => `<td>${c}</td>`).join("");
    return row;
  }));
  $("metrics").hidden = false;
}
