// A city's buildings as canvas tiles (Leaflet's GridLayer): each tile draws only the buildings
// its bucket grid meets, batched by colour; a building under a pixel at the tile's zoom is one
// dot, not a polygon; zoomed out, a tile is cut from a coarse raster of the whole city, built
// once. Tiles are kept while in view, so a pan draws only the tiles it uncovers; they are drawn
// a few per frame (a time budget), so no frame waits for a whole view.
import { buildingAt, buildingsIn, cityIndex } from "./city_index.js";
import { cityRaster, fromRaster, rasterCell } from "./city_raster.js";
import { describe } from "./heights.js";

const TILE_PX = 256;
const FRAME_BUDGET_MS = 12; // tile drawing per animation frame, before the next frame is let through
const OUTLINE_FROM_PX = 4; // buildings at least this wide get their outline

function tracePolygon(ctx, index, b, scale, ox, oy) {
  const { vertices, ringStart, firstRing } = index;
  for (let r = firstRing[b]; r < firstRing[b + 1]; r++) {
    const first = ringStart[r];
    ctx.moveTo(vertices[2 * first] * scale - ox, vertices[2 * first + 1] * scale - oy);
    for (let i = first + 1; i < ringStart[r + 1]; i++) ctx.lineTo(vertices[2 * i] * scale - ox, vertices[2 * i + 1] * scale - oy);
    ctx.closePath();
  }
}

function sortedByStyle(index, found, scale) {
  // per style: [dots, polygons] (building indices); a dot is a building under a pixel
  const groups = index.styles.map(() => [[], []]);
  for (const b of found) {
    const width = (index.boxes[4 * b + 2] - index.boxes[4 * b]) * scale, height = (index.boxes[4 * b + 3] - index.boxes[4 * b + 1]) * scale;
    groups[index.styleOfBuilding[b]][width < 1 && height < 1 ? 0 : 1].push(b);
  }
  return groups;
}

function drawTile(ctx, index, coords, scale) {
  // the tile's buildings, or the raster's cut where its cells are under a pixel: {polygons, dots, raster}
  const ox = coords.x * TILE_PX, oy = coords.y * TILE_PX, pad = 1 / scale; // an outline's pixel
  if (scale * rasterCell(index.extent) <= 1) {
    index.raster ??= cityRaster(index); // built at the first zoomed-out tile
    fromRaster(ctx, index.raster, ox, oy, scale, TILE_PX);
    return { polygons: 0, dots: 0, raster: 1 };
  }
  const found = buildingsIn(index, ox / scale - pad, oy / scale - pad, (ox + TILE_PX) / scale + pad, (oy + TILE_PX) / scale + pad);
  const counts = { polygons: 0, dots: 0, raster: 0 };
  sortedByStyle(index, found, scale).forEach(([dots, polygons], s) => {
    const style = index.styles[s];
    ctx.fillStyle = style.fill;
    ctx.beginPath();
    for (const b of dots) ctx.rect(Math.floor(index.boxes[4 * b] * scale - ox), Math.floor(index.boxes[4 * b + 1] * scale - oy), 1, 1);
    ctx.fill();
    const outlined = [];
    for (const b of polygons) { // one path per building: its rings by the even-odd rule (holes)
      ctx.beginPath();
      tracePolygon(ctx, index, b, scale, ox, oy);
      ctx.fill("evenodd");
      if ((index.boxes[4 * b + 2] - index.boxes[4 * b]) * scale >= OUTLINE_FROM_PX) outlined.push(b);
    }
    ctx.strokeStyle = style.outline;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (const b of outlined) tracePolygon(ctx, index, b, scale, ox, oy);
    ctx.stroke();
    counts.polygons += polygons.length;
    counts.dots += dots.length;
  });
  return counts;
}

const CityTiles = L.GridLayer.extend({
  initialize(index, options) {
    L.GridLayer.prototype.initialize.call(this, options);
    this._index = index;
    this._queue = [];
    this._live = new Map(); // tile key -> {polygons, dots} of the tiles drawn and still on the map
    this.on("tileunload", (event) => { event.tile.cancelled = true; this._live.delete(event.tile.key); });
  },

  createTile(coords, done) { // two parameters: Leaflet then waits for done()
    const tile = L.DomUtil.create("canvas", "sky-city-tile");
    const ratio = window.devicePixelRatio || 1;
    tile.width = tile.height = TILE_PX * ratio;
    tile.key = `${coords.x}:${coords.y}:${coords.z}`;
    this._queue.push({ tile, coords, done, ratio });
    if (this._queue.length === 1) L.Util.requestAnimFrame(() => this._drawQueued());
    return tile;
  },

  _drawQueued() {
    if (!this._map) { this._queue = []; return; } // the map was closed (another map shown)
    const started = performance.now(), crs = this._map.options.crs;
    while (this._queue.length && performance.now() - started < FRAME_BUDGET_MS) {
      const { tile, coords, done, ratio } = this._queue.shift();
      if (tile.cancelled) continue;
      const ctx = tile.getContext("2d");
      ctx.scale(ratio, ratio);
      this._live.set(tile.key, drawTile(ctx, this._index, coords, crs.scale(coords.z) / crs.scale(0)));
      done(null, tile);
    }
    if (this._queue.length) L.Util.requestAnimFrame(() => this._drawQueued());
    else this.fire("drawn", this.counts());
  },

  counts() {
    // polygons and dots drawn in the tiles of the view's zoom (a building on two tiles counts twice)
    let polygons = 0, dots = 0, raster = 0;
    for (const [key, c] of this._live) {
      if (Number(key.split(":")[2]) === this._tileZoom) { polygons += c.polygons; dots += c.dots; raster += c.raster; }
    }
    return { polygons, dots, raster, pending: this._queue.filter((queued) => !queued.tile.cancelled).length };
  },
});

function hoverTooltips(map, index) {
  // one tooltip, naming the building under the mouse (looked up in the grid once a frame)
  const tooltip = L.tooltip({ direction: "top", offset: [0, -6] });
  let pending = null;
  map.on("mousemove", (event) => {
    if (pending) { pending = event; return; }
    pending = event;
    L.Util.requestAnimFrame(() => {
      const { latlng } = pending, point = map.project(latlng, 0);
      pending = null;
      const o = buildingAt(index, point.x, point.y);
      if (o) tooltip.setLatLng(latlng).setContent(describe(o)).addTo(map);
      else tooltip.remove();
    });
  });
  map.on("mouseout", () => tooltip.remove());
}

export function drawCity(map, buildings, bounds) {
  // the city's buildings on tiles (index built once); the layer fires "drawn" with its counts
  const crs = map.options.crs;
  const index = cityIndex(buildings, (p) => { const q = crs.latLngToPoint(L.latLng(p[1], p[0]), 0); return [q.x, q.y]; });
  const layer = new CityTiles(index, { tileSize: TILE_PX, bounds, noWrap: true, minZoom: map.getMinZoom(), maxZoom: map.getMaxZoom(), updateWhenZooming: false, keepBuffer: 1 });
  layer.addTo(map);
  hoverTooltips(map, index);
  return layer;
}
