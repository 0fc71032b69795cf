// The map's frame: local metres or GeoJSON lon/lat, to Leaflet's latlng and back, a projection
// to metres around the map's middle, and the obstacles' rings and heights read from a map
// document. Leaflet (L) is the page's global.
import { heightsOf } from "./heights.js";

const EARTH_RADIUS_M = 6371008.8;

export const toLatLng = (point) => L.latLng(point[1], point[0]); // local: (y, x); GeoJSON: (lat, lon)
export const fromLatLng = (latlng) => [latlng.lng, latlng.lat];

export function projection(doc, geographic) {
  if (!geographic) return { forward: (p) => [p[0], p[1]], inverse: (p) => [p[0], p[1]] };
  let lonMin = Infinity, lonMax = -Infinity, latMin = Infinity, latMax = -Infinity; // no spread: a city has millions
  for (const f of doc.features) {
    forEachRing(f.geometry, (ring) => ring.forEach((p) => {
      lonMin = Math.min(lonMin, p[0]); lonMax = Math.max(lonMax, p[0]); latMin = Math.min(latMin, p[1]); latMax = Math.max(latMax, p[1]);
    }));
  }
  const lon0 = (lonMin + lonMax) / 2, lat0 = (latMin + latMax) / 2;
  const kx = (Math.PI / 180) * EARTH_RADIUS_M * Math.cos((lat0 * Math.PI) / 180), ky = (Math.PI / 180) * EARTH_RADIUS_M;
  return { forward: (p) => [(p[0] - lon0) * kx, (p[1] - lat0) * ky], inverse: (p) => [p[0] / kx + lon0, p[1] / ky + lat0] };
}

function forEachRing(geometry, visit) {
  if (!geometry) return;
  if (geometry.type === "Polygon") geometry.coordinates.forEach(visit);
  if (geometry.type === "MultiPolygon") geometry.coordinates.forEach((poly) => poly.forEach(visit));
}

export function obstacleRings(doc, geographic) {
  // [{id, kind, rings: [[x, y], ...][], base, top, active}] in the map's frame, with their heights
  if (!geographic) {
    return (doc.obstacles || []).map((o, i) => {
      const kind = o.kind || "building";
      return { id: o.id ?? String(i), kind, rings: [o.polygon, ...(o.holes || [])], ...heightsOf(o, kind, doc, false) };
    });
  }
  const result = [];
  doc.features.forEach((f, i) => {
    const rings = [];
    forEachRing(f.geometry, (ring) => rings.push(ring));
    const given = (f.properties || {}).kind;
    const kind = given === "no_fly" || given === "soft" ? given : "building";
    if (rings.length) result.push({ id: String(f.id ?? i), kind, rings, ...heightsOf(f, kind, doc, true) });
  });
  return result;
}

export function areaBounds(doc, obstacles, geographic) {
  if (!geographic) {
    const [x0, y0, x1, y1] = doc.bounds;
    return L.latLngBounds([y0, x0], [y1, x1]);
  }
  if (doc.bbox) return L.latLngBounds([doc.bbox[1], doc.bbox[0]], [doc.bbox[3], doc.bbox[2]]);
  const bounds = L.latLngBounds([]);
  for (const o of obstacles) for (const p of o.rings[0]) bounds.extend(toLatLng(p));
  return bounds;
}
