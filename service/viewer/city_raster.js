// The whole city as one coarse raster, built once: each building fills the raster cells its box
// covers, in its colour. A zoomed-out tile (a raster cell no wider than one of its pixels) is cut
// from it instead of drawing its thousands of buildings.
const RASTER_PX = 2048; // the raster's longer side, pixels

function rgbOf(hex) {
  const value = parseInt(hex.slice(1), 16);
  return [value >> 16, (value >> 8) & 255, value & 255];
}

export function rasterCell([x0, y0, x1, y1]) {
  // the raster's cell over a city's extent (zoom-0 pixels)
  return Math.max(x1 - x0, y1 - y0, 1e-9) / RASTER_PX;
}

export function cityRaster(index) {
  // {canvas, x0, y0, cell}: the raster, its corner and its cell (zoom-0 pixels)
  const { boxes, count, styleOfBuilding } = index, [x0, y0, x1, y1] = index.extent;
  const cell = rasterCell(index.extent);
  const width = Math.max(1, Math.ceil((x1 - x0) / cell)), height = Math.max(1, Math.ceil((y1 - y0) / cell));
  const pixels = new Uint8ClampedArray(4 * width * height), colours = index.styles.map((s) => rgbOf(s.fill));
  const column = (x) => Math.min(width - 1, Math.floor((x - x0) / cell)), row = (y) => Math.min(height - 1, Math.floor((y - y0) / cell));
  for (let b = 0; b < count; b++) {
    const [red, green, blue] = colours[styleOfBuilding[b]];
    for (let r = row(boxes[4 * b + 1]); r <= row(boxes[4 * b + 3]); r++) {
      for (let c = column(boxes[4 * b]); c <= column(boxes[4 * b + 2]); c++) pixels.set([red, green, blue, 255], 4 * (r * width + c));
    }
  }
  const canvas = document.createElement("canvas");
  canvas.width = width;
  canvas.height = height;
  canvas.getContext("2d").putImageData(new ImageData(pixels, width, height), 0, 0);
  return { canvas, x0, y0, cell };
}

export function fromRaster(ctx, raster, ox, oy, scale, tilePx) {
  // the tile at (ox, oy) (its pixels at this scale) cut from the raster, smoothed down
  ctx.imageSmoothingEnabled = true;
  ctx.imageSmoothingQuality = "high";
  const side = tilePx / (scale * raster.cell);
  ctx.drawImage(raster.canvas, (ox / scale - raster.x0) / raster.cell, (oy / scale - raster.y0) / raster.cell, side, side, 0, 0, tilePx, tilePx);
}
