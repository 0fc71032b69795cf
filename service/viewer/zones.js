// The zones a map's zone files brought, read from the map's summary (POST /v1/maps, GET
// /v1/maps/{id}: file_zones) as the viewer's obstacles: in the map's frame, with their floor,
// ceiling, periods, restriction, name and file, and the circle a zone was published as.

const CIRCLE_SIDES = 64; // the service plans round a circle as the 64-gon that contains it

function circleRing(circle, project) {
  // the polygon planned round a circle, in the map's frame: its vertices on the widened radius
  const [x, y] = project.forward(circle.center);
  const radius = circle.radius_m / Math.cos(Math.PI / CIRCLE_SIDES);
  const ring = [];
  for (let k = 0; k < CIRCLE_SIDES; k++) {
    const angle = (2 * Math.PI * k) / CIRCLE_SIDES;
    ring.push(project.inverse([x + radius * Math.cos(angle), y + radius * Math.sin(angle)]));
  }
  return ring;
}

export function fileZones(summary, project) {
  // [{id, kind, rings, base, top, active, circle, restriction, name, file}]: rings are every
  // polygon's rings (read by the even-odd rule), a circle's the polygon planned round it
  return ((summary && summary.file_zones) || []).map((zone) => ({
    id: zone.id,
    kind: zone.weight === null || zone.weight === undefined ? "no_fly" : "soft",
    rings: zone.circle ? [circleRing(zone.circle, project)] : zone.polygons.flat(),
    base: zone.floor_m,
    top: zone.ceiling_m ?? Infinity,
    active: zone.active,
    circle: zone.circle,
    restriction: zone.restriction,
    weight: zone.weight,
    name: zone.name,
    file: zone.file,
  }));
}

export function zoneFileNotes(summary) {
  // what the status line says of the map's zone files: zones drawn, elements left out
  const drawn = ((summary && summary.file_zones) || []).length, left = ((summary && summary.ignored) || []).length;
  const notes = drawn ? [`${drawn} of them from its zone files.`] : [];
  if (left) notes.push(`${left} element${left === 1 ? "" : "s"} of its zone files left out or read in part (the map's ignored).`);
  return notes;
}
