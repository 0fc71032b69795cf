// The height profile of a plan: distance along the path (x) against height above ground (z), with
// the level, the vertical legs and the footprints the path passes over or under, drawn as SVG;
// a place on it is a distance along the path, which the viewer marks on the map and back.
import { colourOf } from "./heights.js";

const SVG = "http://www.w3.org/2000/svg";
const SIZE = { width: 576, height: 220, left: 48, right: 14, top: 18, bottom: 34 };
const PLOT = { width: SIZE.width - SIZE.left - SIZE.right, height: SIZE.height - SIZE.top - SIZE.bottom };
const STEPS = [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000, 10000, 20000, 50000];

export function alongPath(waypoints, forward) {
  // [{d, z, p}]: each waypoint's horizontal distance from the start (m), height and place (metres)
  let d = 0, last = null;
  return waypoints.map((w) => {
    const p = forward([w.x, w.y]);
    if (last) d += Math.hypot(p[0] - last[0], p[1] - last[1]);
    last = p;
    return { d, z: w.z, p };
  });
}

export function placeAt(samples, d) {
  // {p, z} at distance d along the path (the first point of a vertical leg there)
  const clamped = Math.max(0, Math.min(d, samples[samples.length - 1].d));
  for (let i = 0; i + 1 < samples.length; i++) {
    const a = samples[i], b = samples[i + 1];
    if (clamped > b.d) continue;
    const f = b.d > a.d ? (clamped - a.d) / (b.d - a.d) : 0;
    return { p: [a.p[0] + f * (b.p[0] - a.p[0]), a.p[1] + f * (b.p[1] - a.p[1])], z: a.z + f * (b.z - a.z) };
  }
  const last = samples[samples.length - 1];
  return { p: last.p, z: last.z };
}

export function distanceTo(samples, point) {
  // the distance along the path of its nearest point to point (metres)
  let best = { gap: Infinity, d: 0 };
  for (let i = 0; i + 1 < samples.length; i++) {
    const a = samples[i].p, b = samples[i + 1].p, dx = b[0] - a[0], dy = b[1] - a[1], length2 = dx * dx + dy * dy;
    const t = length2 === 0 ? 0 : Math.max(0, Math.min(1, ((point[0] - a[0]) * dx + (point[1] - a[1]) * dy) / length2));
    const gap = Math.hypot(a[0] + t * dx - point[0], a[1] + t * dy - point[1]);
    if (gap < best.gap) best = { gap, d: samples[i].d + t * (samples[i + 1].d - samples[i].d) };
  }
  return best.d;
}

function step(span) {
  // a tick step giving at most six ticks over span
  return STEPS.find((s) => span / s <= 6) || STEPS[STEPS.length - 1];
}

function element(name, attributes, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, String(value));
  if (parent) parent.append(node);
  return node;
}

function text(content, attributes, parent) {
  element("text", attributes, parent).textContent = content;
}

function heightRange(samples, crossings) {
  // the top of the z axis: above the path and the floors and undersides over it
  const highest = Math.max(...samples.map((s) => s.z));
  const over = crossings.map((c) => c.obstacle.base).filter((z) => z > 0 && Number.isFinite(z));
  const top = Math.max(highest * 1.25, highest + 10, ...over.map((z) => z * 1.15));
  return Math.ceil(top / step(top)) * step(top);
}

function axes(svg, scale, length, zTop) {
  const group = element("g", { class: "sky-profile-axes" }, svg);
  for (let z = 0, s = step(zTop); z <= zTop + 1e-9; z += s) {
    element("line", { x1: SIZE.left, x2: SIZE.left + PLOT.width, y1: scale.y(z), y2: scale.y(z), class: "grid" }, group);
    text(`${z}`, { x: SIZE.left - 6, y: scale.y(z) + 4, "text-anchor": "end" }, group);
  }
  for (let d = 0, s = step(length); d <= length + 1e-9; d += s) {
    text(`${d}`, { x: scale.x(d), y: SIZE.top + PLOT.height + 15, "text-anchor": "middle" }, group);
  }
  text("m along the path", { x: SIZE.left + PLOT.width, y: SIZE.height - 3, "text-anchor": "end" }, group);
  text("z m", { x: 4, y: SIZE.top - 6 }, group);
}

function footprints(svg, scale, crossings, zTop) {
  // each stretch over or under a footprint, from its base to its top (clipped to the axis)
  const group = element("g", { class: "sky-profile-footprints" }, svg);
  for (const c of crossings) {
    const o = c.obstacle, top = Math.min(o.top, zTop), zone = o.kind === "no_fly";
    const box = element("rect", {
      x: scale.x(c.from_m), width: Math.max(1, scale.x(c.to_m) - scale.x(c.from_m)), y: scale.y(top), height: scale.y(o.base) - scale.y(top),
      fill: colourOf(o), class: `sky-profile-obstacle sky-${o.kind}${zone && o.active ? " periodic" : ""}`,
      "data-id": o.id, "data-from-m": c.from_m.toFixed(2), "data-to-m": c.to_m.toFixed(2),
    }, group);
    element("title", {}, box).textContent = `${zone ? "no-fly zone" : "building"} ${o.id}, ${c.from_m.toFixed(0)}-${c.to_m.toFixed(0)} m along`;
  }
}

function legs(svg, scale, samples) {
  // the vertical legs (take-off and climb, descent and landing), drawn over the path, named
  let count = 0;
  for (let i = 0; i + 1 < samples.length; i++) {
    const a = samples[i], b = samples[i + 1];
    if (b.d - a.d > 1e-6 || a.z === b.z) continue;
    count += 1;
    const x = scale.x(a.d);
    element("line", { x1: x, x2: x, y1: scale.y(a.z), y2: scale.y(b.z), class: "sky-profile-leg" }, svg);
    const label = `${b.z > a.z ? "climb" : "descent"} ${Math.abs(b.z - a.z).toFixed(0)} m`;
    const atStart = a.d < samples[samples.length - 1].d / 2;
    text(label, { x: x + (atStart ? 5 : -5), y: scale.y((a.z + b.z) / 2), "text-anchor": atStart ? "start" : "end", class: "sky-profile-leg-label" }, svg);
  }
  return count;
}

export function drawProfile(svg, samples, crossings, level, onHover) {
  // draws the profile into svg; returns mark(d | null), which shows the cursor at distance d
  svg.replaceChildren();
  svg.setAttribute("viewBox", `0 0 ${SIZE.width} ${SIZE.height}`);
  const length = samples[samples.length - 1].d || 1, zTop = heightRange(samples, crossings);
  const scale = { x: (d) => SIZE.left + (d / length) * PLOT.width, y: (z) => SIZE.top + PLOT.height * (1 - z / zTop) };
  element("rect", { x: SIZE.left, y: SIZE.top, width: PLOT.width, height: PLOT.height, class: "sky-profile-plot" }, svg);
  axes(svg, scale, length, zTop);
  footprints(svg, scale, crossings, zTop);
  if (level !== null && level !== undefined) {
    element("line", { x1: SIZE.left, x2: SIZE.left + PLOT.width, y1: scale.y(level), y2: scale.y(level), class: "sky-profile-level" }, svg);
    text(`level ${Number(level.toFixed(1))} m`, { x: SIZE.left + PLOT.width - 4, y: scale.y(level) - 5, "text-anchor": "end", class: "sky-profile-level-label" }, svg);
  }
  const points = samples.map((s) => `${scale.x(s.d).toFixed(2)},${scale.y(s.z).toFixed(2)}`).join(" ");
  element("polyline", { points, class: "sky-profile-line" }, svg);
  const legCount = legs(svg, scale, samples);
  const cursor = element("g", { class: "sky-profile-cursor", visibility: "hidden" }, svg);
  const guide = element("line", { y1: SIZE.top, y2: SIZE.top + PLOT.height }, cursor);
  const dot = element("circle", { r: 5 }, cursor);
  Object.assign(svg.dataset, {
    maxZ: String(Math.max(...samples.map((s) => s.z))), level: String(level ?? ""), lengthM: length.toFixed(2),
    legs: String(legCount), zTop: String(zTop), crossings: String(crossings.length),
  });
  const mark = (d) => {
    cursor.setAttribute("visibility", d === null ? "hidden" : "visible");
    if (d === null) return;
    const x = scale.x(Math.max(0, Math.min(d, length)));
    guide.setAttribute("x1", x.toFixed(2));
    guide.setAttribute("x2", x.toFixed(2));
    dot.setAttribute("cx", x.toFixed(2));
    dot.setAttribute("cy", scale.y(placeAt(samples, d).z).toFixed(2));
    cursor.dataset.d = d.toFixed(2);
  };
  svg.onmousemove = (event) => {
    const box = svg.getBoundingClientRect(), x = ((event.clientX - box.left) / box.width) * SIZE.width;
    onHover(((x - SIZE.left) / PLOT.width) * length);
  };
  svg.onmouseleave = () => onHover(null);
  return mark;
}
