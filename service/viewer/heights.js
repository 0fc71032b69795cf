// Colours by height: an obstacle's heights read from its map, its style, its tooltip and the legend.
// Buildings are coloured by their top, no-fly zones by their floor, in the same bands of height,
// darker where more is in the way (a taller building, a lower floor); a zone from the ground up has
// a colour of its own, darkest; a building without a top is a wall at every height; a zone with
// active periods is dashed.

// The bands, metres above ground: [min, max) each, with a building's colour and a zone's.
const BANDS = [
  { min: 0, max: 10, building: "#fde725", zone: "#a50f15" },
  { min: 10, max: 20, building: "#b5de2b", zone: "#cb181d" },
  { min: 20, max: 30, building: "#6ece58", zone: "#e53935" },
  { min: 30, max: 45, building: "#35b779", zone: "#ef5350" },
  { min: 45, max: 60, building: "#1f9e89", zone: "#f47c6c" },
  { min: 60, max: 90, building: "#26828e", zone: "#f89e8f" },
  { min: 90, max: 120, building: "#31688e", zone: "#fbbfb3" },
  { min: 120, max: Infinity, building: "#443983", zone: "#fde0d9" },
];
const WALL = { colour: "#b9b4aa", outline: "#8c867b" }; // a building at every height (as before heights)
const GROUND_ZONE = "#67000d"; // a zone whose floor is the ground
const ZONE_OUTLINE = "#c5221f";
const PERIODIC_DASH = "6 4";
const SOFT_OUTLINE = "#b06000"; // a soft zone (flown through at a cost): amber, dotted, light
const SOFT_DASH = "2 5";
const LEVEL_HEIGHT_M = 3; // the service's default metres per building level
const VERTICAL_CLEARANCE_M = 5; // the service's default uav.altitude.vertical_clearance_m (the viewer asks no other)

function bandOf(height) {
  return BANDS.find((band) => height >= band.min && height < band.max) || BANDS[BANDS.length - 1];
}

// --- heights as the service reads them (planner.geometry.heights, service.maps.build) ---------
function metres(value) {
  // a number, or a string holding one ("12", "12.5 m"); the service refused the map otherwise
  if (typeof value === "number") return value;
  if (typeof value === "string") {
    const match = /^\s*(\d+(?:\.\d*)?|\.\d+)\s*(?:m)?\s*$/.exec(value);
    if (match) return Number(match[1]);
  }
  return null;
}

function featureHeights(properties, kind, doc) {
  const level = doc.level_height_m || LEVEL_HEIGHT_M, fallback = doc.default_height_m || Infinity;
  if (kind !== "building") return { base: metres(properties.floor_m) || 0, top: metres(properties.ceiling_m) ?? Infinity };
  const height = metres(properties.height), levels = metres(properties["building:levels"]);
  const top = height || (levels ? levels * level : fallback); // a top of 0 says nothing: the default
  const minHeight = metres(properties.min_height), minLevel = metres(properties["building:min_level"]);
  return { base: minHeight ?? (minLevel !== null ? minLevel * level : 0), top };
}

function localHeights(obstacle, kind, doc) {
  if (kind !== "building") return { base: obstacle.floor_m || 0, top: obstacle.ceiling_m ?? Infinity };
  return { base: obstacle.min_height_m || 0, top: obstacle.height_m || doc.default_height_m || Infinity };
}

export function heightsOf(source, kind, doc, geographic) {
  // {base, top, active}: a building's underside and top, a zone's floor and ceiling and periods
  const fields = geographic ? source.properties || {} : source;
  const extent = geographic ? featureHeights(fields, kind, doc) : localHeights(source, kind, doc);
  return { ...extent, active: Array.isArray(fields.active) ? fields.active : null, weight: fields.weight };
}

export function reaches(o, level) {
  // whether a plan at this level keeps round o: not over its top nor under its underside (by the clearance)
  return o.top + VERTICAL_CLEARANCE_M > level && o.base < level + VERTICAL_CLEARANCE_M;
}

// --- how an obstacle is drawn and named ------------------------------------------------------
export function colourOf(o) {
  // buildings by their top, zones by their floor
  if (o.kind === "no_fly" || o.kind === "soft") return o.base > 0 ? bandOf(o.base).zone : GROUND_ZONE;
  return o.top === Infinity ? WALL.colour : bandOf(o.top).building;
}

export function styleOf(o) {
  const fillColor = colourOf(o);
  if (o.kind === "soft") return { color: SOFT_OUTLINE, weight: 2, fillColor, fillOpacity: 0.2, dashArray: SOFT_DASH };
  if (o.kind !== "no_fly") return { color: o.top === Infinity ? WALL.outline : "#5f6368", weight: 1, fillColor, fillOpacity: 1 };
  return { color: ZONE_OUTLINE, weight: 2, fillColor, fillOpacity: 0.6, dashArray: o.active ? PERIODIC_DASH : null };
}

const m = (value) => `${Number(value.toFixed(1))} m`;

function instant(text) {
  // an RFC 3339 instant as "YYYY-MM-DD hh:mm" in UTC (as given where it is none)
  const date = new Date(text);
  return Number.isNaN(date.getTime()) ? String(text) : date.toISOString().slice(0, 16).replace("T", " ");
}

function when(period) {
  // seconds after departure, or two instants in UTC (the day said once when it is one day; an
  // open end, null, said as such)
  if (typeof period.start === "number") return `${period.start} s to ${period.end} s after departure`;
  if (period.start === null || period.end === null) {
    if (period.start === period.end) return "without start or end";
    return period.start === null ? `until ${instant(period.end)} UTC` : `from ${instant(period.start)} UTC on`;
  }
  const start = instant(period.start), end = instant(period.end);
  return start.slice(0, 10) === end.slice(0, 10) ? `${start} to ${end.slice(11)} UTC` : `${start} to ${end} UTC`;
}

function zoneName(o) {
  // its id, and for a zone file's zone its name, restriction and file
  const kind = o.kind === "soft" ? `soft zone (weight ${o.weight})` : "no-fly zone";
  if (o.file === undefined) return `${kind} ${o.id}`;
  return `${kind} ${o.id}${o.name ? ` "${o.name}"` : ""} (${o.restriction}, zone file ${o.file})`;
}

export function describe(o) {
  if (o.kind === "no_fly" || o.kind === "soft") {
    const floor = o.base > 0 ? m(o.base) : `${m(o.base)} (the ground)`;
    const extent = o.top === Infinity ? `from ${floor} up` : `from ${floor} to ${m(o.top)}`;
    const hours = o.active ? `; active ${o.active.map(when).join(", ")}` : "; at every time";
    return `${zoneName(o)}: ${extent}${hours}`;
  }
  if (o.top === Infinity) return `building ${o.id}: a wall at every height`;
  return `building ${o.id}: top ${m(o.top)}${o.base > 0 ? `, underside ${m(o.base)}` : ""}`;
}

// --- the legend -----------------------------------------------------------------------------
function swatch(colour, text, data = {}) {
  const item = document.createElement("li");
  const box = document.createElement("span");
  box.className = "swatch";
  box.style.background = colour;
  item.append(box, text);
  item.dataset.colour = colour;
  Object.assign(item.dataset, data);
  return item;
}

function row(kind, title, { first = [], last = [] } = {}) {
  const list = document.createElement("ul");
  list.dataset.kind = kind;
  const name = document.createElement("li");
  name.className = "title";
  name.textContent = title;
  list.append(name, ...first);
  for (const band of BANDS) {
    const text = band.max === Infinity ? `${band.min}+ m` : `${band.min}-${band.max}`;
    list.append(swatch(band[kind], text, { min: String(band.min), max: String(band.max) }));
  }
  list.append(...last);
  return list;
}

export function drawLegend(box) {
  // a row of bands for buildings (by top, with the wall) and one for zones (by floor, the ground first)
  const wall = swatch(WALL.colour, "wall", { wall: "" });
  const ground = swatch(GROUND_ZONE, "ground", { ground: "" });
  const note = document.createElement("p");
  note.textContent = "Metres above ground; darker: more in the way; wall: a building without a height, at every height. Zones: red outline; ground: from the ground up, the bands: a floor above the ground; dashed: only at times (hours in the tooltip, with a zone file's restriction); amber, dotted: a soft zone, flown through at a cost (its weight).";
  box.replaceChildren(row("building", "building top", { last: [wall] }), row("zone", "zone floor", { first: [ground] }), note);
}
