// Drawing a map's obstacles on Leaflet: every building and zone as SVG, or a city's zones on one
// canvas, only those in view (a city's buildings are city_tiles.js'). A zone published as a circle is drawn as its circle, anything else as its
// polygon; each carries its tooltip (heights.js' describe) and, as SVG, its id on its element.
import { toLatLng } from "./frame.js";
import { describe, styleOf } from "./heights.js";

export const DRAW_ALL_UP_TO = 5000; // obstacles drawn as SVG, all at once; past it (a city) canvas tiles
const MAX_DRAWN = 15000; // the most obstacles a city's view draws

export function withBoxes(o, project) {
  // the obstacle with its rings in metres and its box (metres and lat/lng), computed once
  const metres = o.rings.map((ring) => ring.map(project.forward));
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const ring of metres) {
    for (const [x, y] of ring) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  }
  const low = toLatLng(project.inverse([x0, y0])), high = toLatLng(project.inverse([x1, y1]));
  return { ...o, metres, box: [x0, y0, x1, y1], latLngBox: L.latLngBounds(low, high) };
}

function classOf(o) {
  const zone = o.kind === "no_fly" || o.kind === "soft";
  const extra = [o.active && "sky-periodic", zone && o.file !== undefined && "sky-file-zone", o.circle && "sky-circle"];
  return ["sky-obstacle", `sky-${o.kind}`, ...extra.filter(Boolean)].join(" ");
}

function shapeOf(o, style) {
  if (o.circle) return L.circle(toLatLng(o.circle.center), { ...style, radius: o.circle.radius_m });
  return L.polygon(o.rings.map((ring) => ring.map(toLatLng)), style);
}

export function drawObstacle(o, group, renderer) {
  // buildings coloured by their top, zones by their floor (dashed: only at times); as SVG or canvas
  const style = { ...styleOf(o), className: classOf(o) };
  if (renderer) style.renderer = renderer;
  const shape = shapeOf(o, style).bindTooltip(describe(o)).addTo(group);
  shape.obstacleId = o.id;
  const element = shape.getElement(); // SVG only: a canvas draws no element per obstacle
  if (element) element.dataset.obstacleId = o.id;
}

export function drawInView(map, group, renderer, obstacles) {
  // the obstacles whose box meets the view, largest first, at most MAX_DRAWN of them: {drawn, left}
  group.clearLayers();
  const view = map.getBounds();
  const seen = obstacles.filter((o) => view.intersects(o.latLngBox));
  const size = (o) => (o.box[2] - o.box[0]) * (o.box[3] - o.box[1]);
  const shown = seen.length > MAX_DRAWN ? seen.sort((a, b) => size(b) - size(a)).slice(0, MAX_DRAWN) : seen;
  for (const o of shown) drawObstacle(o, group, renderer);
  return { drawn: shown.length, left: seen.length - shown.length };
}
