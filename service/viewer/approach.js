// The closest approach of a path to the obstacles, for the viewer's smallest-clearance marker:
// the pair of points between the path and the obstacle whose distance is the service's clearance.
// Points and rings are in metres.

const NEAR_M = 60; // how far from the path the closest approach looks first

function closestOnSegment(p, a, b) {
  const dx = b[0] - a[0], dy = b[1] - a[1], length2 = dx * dx + dy * dy;
  const t = length2 === 0 ? 0 : Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2));
  return [a[0] + t * dx, a[1] + t * dy];
}

export function closestApproach(path, obstacles, clearance) {
  // the closest pair of points between the path and the obstacle whose distance is the service's
  // clearance (null: the nearest obstacle); those near the path first
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [x, y] of path) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  const near = obstacles.filter((o) => o.box[0] <= x1 + NEAR_M && o.box[2] >= x0 - NEAR_M && o.box[1] <= y1 + NEAR_M && o.box[3] >= y0 - NEAR_M);
  const best = closestAmong(path, near, clearance);
  const found = best && (clearance === null ? best.distance <= NEAR_M : Math.abs(best.distance - clearance) <= 0.5);
  return found ? best : closestAmong(path, obstacles, clearance);
}

function closestPair(path, o) {
  // the closest pair of points between the path and one obstacle's edges
  let best = null;
  const consider = (onPath, onObstacle) => {
    const distance = Math.hypot(onPath[0] - onObstacle[0], onPath[1] - onObstacle[1]);
    if (!best || distance < best.distance) best = { distance, onPath, onObstacle, obstacleId: o.id };
  };
  for (let i = 0; i + 1 < path.length; i++) {
    const a = path[i], b = path[i + 1];
    for (const ring of o.metres) {
      for (let k = 0; k < ring.length; k++) {
        const c = ring[k], d = ring[(k + 1) % ring.length];
        consider(a, closestOnSegment(a, c, d));
        consider(b, closestOnSegment(b, c, d));
        consider(closestOnSegment(c, a, b), c);
        consider(closestOnSegment(d, a, b), d);
      }
    }
  }
  return best;
}

function closestAmong(path, obstacles, clearance) {
  // the obstacle's pair nearest in distance to clearance (null: the nearest pair of all)
  const target = clearance ?? 0;
  let best = null;
  for (const o of obstacles) {
    const pair = closestPair(path, o);
    if (pair && (!best || Math.abs(pair.distance - target) < Math.abs(best.distance - target))) best = pair;
  }
  return best;
}
