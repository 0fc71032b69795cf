// skyroute viewer: draws a map coloured by height (with the zones of its zone files), plans
// between two clicked points, shows the path, the compared baselines, the point of smallest
// clearance, the plan's height profile and the metrics; plays a replanning run from the service's
// event stream. Plain JavaScript on Leaflet; every request goes to this service.
import { closestApproach } from "./approach.js";
import { crossingsOf } from "./crossings.js";
import { drawCity } from "./city_tiles.js";
import { DRAW_ALL_UP_TO, drawInView, drawObstacle, withBoxes } from "./drawing.js";
import { areaBounds, fromLatLng, obstacleRings, projection, toLatLng } from "./frame.js";
import { drawLegend, reaches } from "./heights.js";
import { COLOURS, figure, metricsTable } from "./metrics.js";
import { alongPath, distanceTo, drawProfile, placeAt } from "./profile.js";
import { replay } from "./replay.js";
import { api, headers } from "./service.js";
import { fileZones, zoneFileNotes } from "./zones.js";
const $ = (id) => document.getElementById(id);
const state = {
  leaflet: null, ref: null, doc: null, geographic: false, obstacles: [], drawn: 0, project: null,
  start: null, goal: null, layers: null, plan: null, uploads: 0, replaying: null, replayLayer: null,
  summary: null, drawnGroup: null, profile: null, city: null, zonesInView: null, dots: 0, rasterTiles: 0,
};

function say(text, isError = false) {
  const status = $("status");
  status.textContent = text;
  status.classList.toggle("error", isError);
}

// --- the map ---------------------------------------------------------------------------
function show(doc, ref, summary) {
  state.doc = doc;
  state.ref = ref;
  state.summary = summary;
  state.geographic = doc.type === "FeatureCollection";
  state.project = projection(doc, state.geographic);
  if (state.leaflet) state.leaflet.remove();
  state.city = null;
  const crs = state.geographic ? L.CRS.EPSG3857 : L.CRS.Simple;
  const map = L.map("map", { crs, minZoom: -6, maxZoom: 22, zoomSnap: 0.25, attributionControl: false });
  state.leaflet = map;
  const own = obstacleRings(doc, state.geographic); // the map's extent: its zone files' zones do not widen it
  map.fitBounds(areaBounds(doc, own, state.geographic), { padding: [12, 12] }); // a view before any layer
  if (!state.geographic) {
    L.rectangle(areaBounds(doc, own, state.geographic), { color: "#9aa0a6", weight: 1, fill: false, interactive: false }).addTo(map);
  }
  state.obstacles = [...own, ...fileZones(summary, state.project)].map((o) => withBoxes(o, state.project));
  const drawn = L.featureGroup().addTo(map);
  state.drawnGroup = drawn;
  if (state.obstacles.length <= DRAW_ALL_UP_TO) {
    for (const o of state.obstacles) drawObstacle(o, drawn);
  } else drawCityMap(map, drawn, areaBounds(doc, own, state.geographic));
  map.on("click", (event) => pick(fromLatLng(event.latlng)));
  state.layers = L.layerGroup().addTo(map);
  state.start = state.goal = state.plan = null;
  $("metrics").hidden = true;
  $("events").hidden = true;
  $("replay").disabled = true;
  clearProfile();
  if (state.obstacles.length <= DRAW_ALL_UP_TO) say(`${state.obstacles.length} obstacles. Click a start, then a goal.${mapNotes()}`);
}

function drawCityMap(map, drawn, bounds) {
  // a city: its buildings on canvas tiles, each drawing what it meets (drawCity); its zones, few,
  // as layers of one canvas, those in view. ?draw=layers draws the buildings as the zones are,
  // as Leaflet layers, the largest in view up to a cap (the way before tiles, for the bench).
  const renderer = L.canvas({ padding: 0.2 });
  const asLayers = new URLSearchParams(location.search).get("draw") === "layers";
  const zones = asLayers ? state.obstacles : state.obstacles.filter((o) => o.kind === "no_fly");
  const redraw = () => { state.zonesInView = drawInView(map, drawn, renderer, zones); sayInView(); };
  map.on("moveend", redraw);
  if (!asLayers) {
    state.city = drawCity(map, state.obstacles.filter((o) => o.kind !== "no_fly"), bounds.pad(0.05));
    state.city.on("drawn", sayInView);
  }
  redraw();
}

function sayInView() {
  // a city: what its view drew, the polygons and the buildings under a pixel drawn as dots
  const zones = state.zonesInView, city = state.city ? state.city.counts() : { polygons: 0, dots: 0, raster: 0 };
  state.drawn = zones.drawn + city.polygons;
  state.dots = city.dots;
  state.rasterTiles = city.raster;
  const dots = city.dots ? `, ${city.dots} under a pixel as dots` : "";
  const raster = city.raster ? ", the city as a coarse raster (zoom in for each building)" : "";
  const left = zones.left ? ` (${zones.left} small ones left out: zoom in)` : "";
  say(`${state.obstacles.length} obstacles, ${state.drawn} drawn in view${dots}${raster}${left}. Click a start, then a goal.${mapNotes()}`);
}

function mapNotes() {
  // what the service built from the map beyond what its content shows
  const summary = state.summary || {}, notes = zoneFileNotes(summary);
  return notes.map((text) => ` ${text}`).join("");
}

async function loadDemo() {
  try {
    const document_ = await api("GET", "/v1/maps/demo");
    show(document_.map, { map_id: "demo" }, document_);
  } catch (error) {
    say(`Could not load the demo map: ${error.message}`, true);
  }
}

async function loadRegistered(mapId) {
  // a map registered before (/?map=<id>): its document from the service
  try {
    const document_ = await api("GET", `/v1/maps/${mapId}`);
    $("map-choice").add(new Option(`map ${mapId.slice(0, 8)}`, mapId, true, true));
    uploaded[mapId] = { doc: document_.map, summary: document_ };
    show(document_.map, { map_id: mapId }, document_);
  } catch (error) {
    say(`Could not load map ${mapId}: ${error.message}`, true);
  }
}

async function upload(file) {
  let doc;
  try {
    doc = JSON.parse(await file.text());
  } catch (error) {
    say(`${file.name}: not valid JSON (${error.message})`, true);
    return;
  }
  try {
    const summary = await api("POST", "/v1/maps", doc);
    const choice = $("map-choice");
    const option = new Option(file.name, summary.map_id, true, true);
    choice.add(option);
    state.uploads += 1;
    uploaded[summary.map_id] = { doc, summary };
    show(doc, { map_id: summary.map_id }, summary);
  } catch (error) {
    say(`${file.name}: ${error.message}`, true);
  }
}
const uploaded = {};

// --- planning --------------------------------------------------------------------------
function pick(point) {
  if (state.replaying) return;
  if (!state.start || state.goal) {
    state.start = point;
    state.goal = null;
    state.layers.clearLayers();
    clearProfile();
    if (state.replayLayer) state.replayLayer.remove();
    marker(point, "#188038", "start");
    say("Now click a goal.");
    return;
  }
  state.goal = point;
  marker(point, "#c5221f", "goal");
  plan();
}

function marker(point, colour, label) {
  L.circleMarker(toLatLng(point), { radius: 7, color: "#fff", weight: 2, fillColor: colour, fillOpacity: 1, className: `sky-${label}` })
    .bindTooltip(label).addTo(state.layers);
}

const compared = () => [...document.querySelectorAll("#compare input:checked")].map((box) => box.value).filter((name) => name !== $("algorithm").value);

function request() {
  // the map, start and goal; with a level asked for, an envelope of that one level
  const base = { ...state.ref, start: state.start, goal: state.goal };
  const level = $("level").value;
  if (level !== "") base.uav = { altitude: { min_m: Number(level), max_m: Number(level), cruise_m: Number(level) } };
  return base;
}

async function plan() {
  const algorithm = $("algorithm").value;
  const base = request();
  say(`Planning with ${algorithm}...`);
  try {
    const result = await api("POST", "/v1/plan", { ...base, planner: { algorithm }, compare: compared() });
    const paths = {};
    for (const name of Object.keys(result.baselines)) {
      paths[name] = await api("POST", "/v1/plan", { ...base, planner: { algorithm: name } }).catch(() => null);
    }
    state.plan = result;
    draw(result, paths);
    metricsTable(result);
    profile(result);
    $("replay").disabled = false;
    say(result.reached ? "Planned. Click a new start to plan again." : `The plan stopped short of the goal (${result.status}) after ${result.metrics.length_m.toFixed(0)} m.`);
  } catch (error) {
    say(error.message, true);
  }
}

function line(points, colour, options = {}) {
  return L.polyline(points.map(toLatLng), { color: colour, weight: 4, opacity: 0.95, ...options }).addTo(state.layers);
}

function draw(result, paths) {
  for (const [name, other] of Object.entries(paths)) {
    if (other) line(other.waypoints.map((w) => [w.x, w.y]), COLOURS[name] || "#5f6368", { weight: 2.5, dashArray: "7 5", className: `sky-baseline sky-baseline-${name}` })
      .bindTooltip(`${name}: ${other.metrics.length_m.toFixed(0)} m`);
  }
  const points = result.waypoints.map((w) => [w.x, w.y]);
  line(points, COLOURS[result.algorithm] || "#1a5fd0", { className: "sky-path" })
    .bindTooltip(`${result.algorithm}: ${result.metrics.length_m.toFixed(0)} m`)
    .on("mousemove", (event) => state.profile && markAlong(distanceTo(state.profile.samples, state.project.forward(fromLatLng(event.latlng)))))
    .on("mouseout", () => markAlong(null));
  const level = atLevel(result) ? result.metrics.cruise_m : null; // a plan at a level keeps round what reaches it
  const candidates = level === null ? state.obstacles : state.obstacles.filter((o) => reaches(o, level));
  // drawn in plan view: at a level, the horizontal figure (min_clearance_m is then in 3D)
  const m = result.metrics, horizontal = level === null ? m.min_clearance_m : m.min_clearance_horizontal_m;
  const approach = closestApproach(points.map(state.project.forward), candidates, horizontal);
  const in3d = level === null || m.min_clearance_m === null ? "" : `; in 3D ${m.min_clearance_m.toFixed(2)} m, ${m.nearest_obstacle}`;
  if (approach) {
    const onPath = state.project.inverse(approach.onPath), onObstacle = state.project.inverse(approach.onObstacle);
    const clearance = horizontal ?? approach.distance;
    line([onPath, onObstacle], "#c5221f", { weight: 2, className: "sky-clearance-line" });
    L.circle(toLatLng(onPath), { radius: clearance, color: "#c5221f", weight: 2, fill: false, className: "sky-clearance" }).addTo(state.layers)
      .bindTooltip(`smallest clearance ${clearance.toFixed(2)} m (${approach.obstacleId})${in3d}`, { permanent: true, direction: "auto", className: "sky-label" });
  }
  marker(state.start, "#188038", "start");
  marker(state.goal, "#c5221f", "goal");
}

// --- the height profile: beside the map, a place on it marked on the map and back --------
const atLevel = (result) => result.metrics.climb_m !== null; // a flat plan has no vertical legs

function clearProfile() {
  state.profile = null;
  $("profile-box").hidden = true;
  $("profile-note").hidden = true;
}

function profile(result) {
  // a plan at a level: its profile; a flat plan (no level, every z the cruise height): a note
  clearProfile();
  if (!atLevel(result)) {
    $("profile-note").textContent = `A flat plan: every waypoint at ${figure(result.waypoints[0].z, 0)} m, the cruise height; no level or vertical legs to draw (the map has no heights and no level was asked).`;
    $("profile-note").hidden = false;
    return;
  }
  const samples = alongPath(result.waypoints, state.project.forward);
  const crossings = crossingsOf(samples, state.obstacles);
  const marker = L.circleMarker(toLatLng([result.waypoints[0].x, result.waypoints[0].y]), { radius: 6, color: "#202124", weight: 2, fillColor: "#fff", fillOpacity: 1, className: "sky-profile-mark", interactive: false });
  $("profile-box").hidden = false;
  const mark = drawProfile($("profile"), samples, crossings, result.metrics.cruise_m, markAlong);
  state.profile = { samples, marker, mark };
}

function markAlong(d) {
  // the place d metres along the plan, on the profile and on the map (null: neither)
  if (!state.profile) return;
  const { samples, marker, mark } = state.profile;
  mark(d);
  if (d === null) {
    marker.remove();
    return;
  }
  marker.setLatLng(toLatLng(state.project.inverse(placeAt(samples, d).p))).addTo(state.layers);
}


// --- wiring ----------------------------------------------------------------------------
$("map-choice").addEventListener("change", async (event) => {
  const id = event.target.value;
  if (id === "demo") return loadDemo();
  show(uploaded[id].doc, { map_id: id }, uploaded[id].summary);
});
$("upload").addEventListener("change", (event) => event.target.files[0] && upload(event.target.files[0]));
$("replay").addEventListener("click", () => replay({ state, headers, say, line, toLatLng, request }));
drawLegend($("legend"));

window.skyrouteViewer = {
  state,
  // where a point of the map's frame is on the page (for tests and for people who script it)
  pagePoint(point) {
    const inner = state.leaflet.latLngToContainerPoint(toLatLng(point));
    const box = $("map").getBoundingClientRect();
    return { x: box.left + inner.x, y: box.top + inner.y };
  },
};
const registered = new URLSearchParams(location.search).get("map");
if (registered) loadRegistered(registered);
else loadDemo();
