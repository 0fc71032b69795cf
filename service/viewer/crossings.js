// What a plan passes over or under: the stretches of its path, by distance along it, inside each
// obstacle's footprint (in plan view), for the height profile. Rings are in metres; an obstacle's
// rings (outer rings and holes alike) are read by the even-odd rule.

function inside(point, rings) {
  let odd = false;
  for (const ring of rings) {
    for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
      const [xi, yi] = ring[i], [xj, yj] = ring[j];
      if (yi > point[1] !== yj > point[1] && point[0] < ((xj - xi) * (point[1] - yi)) / (yj - yi) + xi) odd = !odd;
    }
  }
  return odd;
}

function cutsOf(a, b, rings) {
  // where the segment a-b meets the rings' edges: parameters in (0, 1)
  const cuts = [];
  const dx = b[0] - a[0], dy = b[1] - a[1];
  for (const ring of rings) {
    for (let k = 0; k < ring.length; k++) {
      const c = ring[k], d = ring[(k + 1) % ring.length];
      const ex = d[0] - c[0], ey = d[1] - c[1], denominator = dx * ey - dy * ex;
      if (denominator === 0) continue; // parallel: the midpoints' test decides
      const t = ((c[0] - a[0]) * ey - (c[1] - a[1]) * ex) / denominator;
      const u = ((c[0] - a[0]) * dy - (c[1] - a[1]) * dx) / denominator;
      if (t > 0 && t < 1 && u >= 0 && u <= 1) cuts.push(t);
    }
  }
  return cuts;
}

function meetsBox(a, b, box) {
  return Math.max(a[0], b[0]) >= box[0] && Math.min(a[0], b[0]) <= box[2] && Math.max(a[1], b[1]) >= box[1] && Math.min(a[1], b[1]) <= box[3];
}

function stretchesOn(a, b, rings) {
  // the parts [t0, t1] of the segment a-b inside the rings
  const ts = [0, ...cutsOf(a, b, rings).sort((p, q) => p - q), 1];
  const parts = [];
  for (let i = 0; i + 1 < ts.length; i++) {
    const t0 = ts[i], t1 = ts[i + 1], middle = (t0 + t1) / 2;
    if (t1 - t0 < 1e-9 || !inside([a[0] + middle * (b[0] - a[0]), a[1] + middle * (b[1] - a[1])], rings)) continue;
    const last = parts[parts.length - 1];
    if (last && Math.abs(last[1] - t0) < 1e-9) last[1] = t1;
    else parts.push([t0, t1]);
  }
  return parts;
}

export function crossingsOf(samples, obstacles) {
  // [{obstacle, from_m, to_m}]: samples [{d, p}] of the path (metres), obstacles with metres and box
  const result = [];
  for (let i = 0; i + 1 < samples.length; i++) {
    const a = samples[i], b = samples[i + 1], length = b.d - a.d;
    if (length <= 0) continue; // a vertical leg passes over no footprint of its own
    for (const obstacle of obstacles) {
      if (!meetsBox(a.p, b.p, obstacle.box)) continue;
      for (const [t0, t1] of stretchesOn(a.p, b.p, obstacle.metres)) {
        const from = a.d + t0 * length, to = a.d + t1 * length;
        const last = result.findLast((c) => c.obstacle === obstacle);
        if (last && Math.abs(last.to_m - from) < 1e-6) last.to_m = to; // across a waypoint
        else result.push({ obstacle, from_m: from, to_m: to });
      }
    }
  }
  return result;
}
