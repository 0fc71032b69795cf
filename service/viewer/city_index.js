// A city's buildings packed once for drawing: every vertex in zoom-0 pixels in one typed array,
// each building's box and style, and a grid of buckets over the boxes, so that a view (a tile)
// reads only the buildings whose bucket it meets and a point finds the building under it.
import { styleOf } from "./heights.js";

const PER_BUCKET = 8; // buildings per bucket, on average: the grid's cell is sized for this

function packRings(buildings, toPixel) {
  // vertices (x, y interleaved), ring starts (offsets into the vertices, one past the last too),
  // each building's first ring, and its box [x0, y0, x1, y1]
  const vertexCount = buildings.reduce((n, o) => n + o.rings.reduce((m, r) => m + r.length, 0), 0);
  const ringCount = buildings.reduce((n, o) => n + o.rings.length, 0);
  const vertices = new Float64Array(2 * vertexCount), ringStart = new Uint32Array(ringCount + 1);
  const firstRing = new Uint32Array(buildings.length + 1), boxes = new Float64Array(4 * buildings.length);
  let v = 0, r = 0;
  buildings.forEach((o, b) => {
    firstRing[b] = r;
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const ring of o.rings) {
      ringStart[r++] = v / 2;
      for (const point of ring) {
        const [x, y] = toPixel(point);
        vertices[v++] = x;
        vertices[v++] = y;
        x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
      }
    }
    boxes.set([x0, y0, x1, y1], 4 * b);
  });
  ringStart[r] = v / 2;
  firstRing[buildings.length] = r;
  return { vertices, ringStart, firstRing, boxes };
}

function paletteOf(buildings) {
  // each building's style as an index into a few distinct styles ({fill, outline})
  const styles = [], index = new Map(), styleOfBuilding = new Uint16Array(buildings.length);
  buildings.forEach((o, b) => {
    const style = styleOf(o), key = `${style.fillColor}|${style.color}`;
    if (!index.has(key)) { index.set(key, styles.length); styles.push({ fill: style.fillColor, outline: style.color }); }
    styleOfBuilding[b] = index.get(key);
  });
  return { styles, styleOfBuilding };
}

function extentOf(boxes, count) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let b = 0; b < count; b++) {
    x0 = Math.min(x0, boxes[4 * b]); y0 = Math.min(y0, boxes[4 * b + 1]);
    x1 = Math.max(x1, boxes[4 * b + 2]); y1 = Math.max(y1, boxes[4 * b + 3]);
  }
  return [x0, y0, x1, y1];
}

function bucketGrid(boxes, count) {
  // buckets of building indices (compressed rows: start per bucket, then the items)
  const [x0, y0, x1, y1] = extentOf(boxes, count);
  const cell = Math.max(Math.sqrt(((x1 - x0) * (y1 - y0) * PER_BUCKET) / Math.max(count, 1)), 1e-9);
  const columns = Math.max(1, Math.ceil((x1 - x0) / cell)), rows = Math.max(1, Math.ceil((y1 - y0) / cell));
  const grid = { x0, y0, cell, columns, rows };
  const spans = (b, visit) => {
    const [c0, r0, c1, r1] = cellRange(grid, boxes[4 * b], boxes[4 * b + 1], boxes[4 * b + 2], boxes[4 * b + 3]);
    for (let row = r0; row <= r1; row++) for (let column = c0; column <= c1; column++) visit(row * columns + column);
  };
  const start = new Uint32Array(columns * rows + 1);
  for (let b = 0; b < count; b++) spans(b, (k) => { start[k + 1] += 1; });
  for (let k = 0; k < columns * rows; k++) start[k + 1] += start[k];
  const items = new Uint32Array(start[columns * rows]), filled = start.slice(0, columns * rows);
  for (let b = 0; b < count; b++) spans(b, (k) => { items[filled[k]++] = b; });
  return { ...grid, start, items };
}

function cellRange(grid, x0, y0, x1, y1) {
  // the buckets' columns and rows [c0, r0, c1, r1] that a box meets, clamped to the grid
  const clamp = (value, most) => Math.min(most, Math.max(0, Math.floor(value)));
  return [
    clamp((x0 - grid.x0) / grid.cell, grid.columns - 1), clamp((y0 - grid.y0) / grid.cell, grid.rows - 1),
    clamp((x1 - grid.x0) / grid.cell, grid.columns - 1), clamp((y1 - grid.y0) / grid.cell, grid.rows - 1),
  ];
}

export function cityIndex(buildings, toPixel) {
  // the packed buildings (toPixel: a point of the map's frame to zoom-0 pixels) and their grid
  const packed = packRings(buildings, toPixel);
  const index = { buildings, count: buildings.length, ...packed, ...paletteOf(buildings), extent: extentOf(packed.boxes, buildings.length) };
  index.grid = bucketGrid(packed.boxes, buildings.length);
  index.stamp = new Uint32Array(buildings.length); // the last query that met each building
  index.query = 0;
  return index;
}

export function buildingsIn(index, x0, y0, x1, y1) {
  // the buildings whose box meets [x0, x1] x [y0, y1] (zoom-0 pixels), each once
  const { grid, boxes, stamp } = index, found = [];
  if (x1 < grid.x0 || y1 < grid.y0 || x0 > grid.x0 + grid.columns * grid.cell || y0 > grid.y0 + grid.rows * grid.cell) return found;
  const query = (index.query = (index.query + 1) >>> 0 || 1);
  const [c0, r0, c1, r1] = cellRange(grid, x0, y0, x1, y1);
  for (let row = r0; row <= r1; row++) {
    for (let column = c0; column <= c1; column++) {
      const k = row * grid.columns + column;
      for (let i = grid.start[k]; i < grid.start[k + 1]; i++) {
        const b = grid.items[i];
        if (stamp[b] === query) continue;
        stamp[b] = query;
        if (boxes[4 * b] <= x1 && boxes[4 * b + 2] >= x0 && boxes[4 * b + 1] <= y1 && boxes[4 * b + 3] >= y0) found.push(b);
      }
    }
  }
  return found;
}

function inside(index, b, x, y) {
  // whether (x, y) is inside building b by the even-odd rule over its rings
  const { vertices, ringStart, firstRing } = index;
  let odd = false;
  for (let r = firstRing[b]; r < firstRing[b + 1]; r++) {
    for (let i = ringStart[r], j = ringStart[r + 1] - 1; i < ringStart[r + 1]; j = i++) {
      const xi = vertices[2 * i], yi = vertices[2 * i + 1], xj = vertices[2 * j], yj = vertices[2 * j + 1];
      if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) odd = !odd;
    }
  }
  return odd;
}

export function buildingAt(index, x, y) {
  // the building under a point (zoom-0 pixels), or null
  const hit = buildingsIn(index, x, y, x, y).find((b) => inside(index, b, x, y));
  return hit === undefined ? null : index.buildings[hit];
}
