// The replanning run: two movers made from the plan, the run from POST /v1/replan/stream with
// its events listed and its replans marked where they happened, then the flown path and the
// movers played back. Takes the viewer's page ({state, headers, say, line, toLatLng, request}).

const $ = (id) => document.getElementById(id);

function positionAt(waypoints, t) {
  // waypoints [{x, y, t}] -> [x, y] at time t (held before the first and after the last)
  if (t <= waypoints[0].t) return [waypoints[0].x, waypoints[0].y];
  for (let i = 0; i + 1 < waypoints.length; i++) {
    const a = waypoints[i], b = waypoints[i + 1];
    if (t <= b.t) {
      const f = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0;
      return [a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)];
    }
  }
  const last = waypoints[waypoints.length - 1];
  return [last.x, last.y];
}

function moversFor(plan, project, geographic) {
  // Two movers made from the plan: one waits beside it and crosses it a third of the way in,
  // one flies across it two thirds of the way in. Their samples are in the map's frame.
  const w = plan.waypoints, flight = w[w.length - 1].t;
  const offset = (p, dx, dy) => project.inverse([project.forward(p)[0] + dx, project.forward(p)[1] + dy]);
  const round = (p) => p.map((v) => Number(v.toFixed(geographic ? 7 : 2)));
  const t1 = flight / 3, t2 = (2 * flight) / 3;
  const p1 = positionAt(w, t1), p2 = positionAt(w, t2);
  return [
    { id: "courier", radius_m: 2.0, samples: [
      { t: 0, position: round(offset(p1, 30, -30)) }, { t: t1 - 12, position: round(offset(p1, 30, -30)) },
      { t: t1, position: round(p1) }, { t: t1 + 12, position: round(offset(p1, -30, 30)) }] },
    { id: "survey-uav", radius_m: 1.5, samples: [
      { t: 0, position: round(offset(p2, -40, 40)) }, { t: t2, position: round(p2) }, { t: t2 + 16, position: round(offset(p2, 40, -40)) }] },
  ];
}

function trackAt(track, t) {
  const samples = track.samples.map((s) => ({ x: s.position[0], y: s.position[1], t: s.t }));
  return positionAt(samples, t);
}

async function* sse(response) {
  const reader = response.body.getReader(), decoder = new TextDecoder();
  let buffer = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buffer += decoder.decode(value, { stream: true });
    let cut;
    while ((cut = buffer.search(/\r?\n\r?\n/)) !== -1) {
      const block = buffer.slice(0, cut);
      buffer = buffer.slice(cut).replace(/^\r?\n\r?\n/, "");
      const event = { event: "message", id: null, data: [] };
      for (const line of block.split(/\r?\n/)) {
        const [field, ...rest] = line.split(":");
        const text = rest.join(":").replace(/^ /, "");
        if (field === "event") event.event = text;
        else if (field === "id") event.id = text;
        else if (field === "data") event.data.push(text);
      }
      if (event.data.length) yield { ...event, data: JSON.parse(event.data.join("\n")) };
    }
  }
}

function note(text, kind) {
  const item = document.createElement("li");
  item.className = kind;
  item.textContent = text;
  $("events").append(item);
  $("events").hidden = false;
}

export async function replay(page) {
  const { state, headers, say, line, toLatLng, request } = page;
  if (!state.plan) return;
  const movers = moversFor(state.plan, state.project, state.geographic);
  state.replaying = true;
  $("replay").disabled = true;
  $("events").replaceChildren();
  if (state.replayLayer) state.replayLayer.remove();
  const layer = L.layerGroup().addTo(state.leaflet);
  state.replayLayer = layer;
  const body = { ...request(), planner: { algorithm: $("algorithm").value },
    moving_obstacles: movers, simulation: { dt_s: 0.5, progress_every: 10 } };
  say("Flying the plan while two obstacles move...");
  let done = null;
  try {
    const response = await fetch("/v1/replan/stream", { method: "POST", headers: { ...headers(), Accept: "text/event-stream" }, body: JSON.stringify(body) });
    if (!response.ok) {
      const problem = await response.json().catch(() => ({}));
      throw new Error(`${problem.detail || response.statusText} (${problem.code || response.status})`);
    }
    for await (const event of sse(response)) {
      const data = event.data;
      if (event.event === "plan") note(`${data.time_s.toFixed(1)} s: plan, ${data.plan.metrics.length_m.toFixed(0)} m`, "plan");
      if (event.event === "replan") {
        const r = data.reason, where = positionAt(data.plan.waypoints, data.time_s);
        const text = `${data.time_s.toFixed(1)} s: replan for ${r.obstacle_id} (predicted ${r.predicted_distance_m === null ? "-" : r.predicted_distance_m.toFixed(1)} m at ${r.conflict_time_s === null ? "-" : r.conflict_time_s.toFixed(1)} s) by ${r.method}`;
        note(text, "replan");
        line(data.plan.waypoints.map((w) => [w.x, w.y]), "#b06000", { weight: 2, dashArray: "3 4", className: "sky-replan-path" }).addTo(layer);
        L.circleMarker(toLatLng(where), { radius: 6, color: "#b06000", weight: 2, fillColor: "#fbbc04", fillOpacity: 1, className: "sky-replan" })
          .bindTooltip(text, { permanent: true, direction: "auto", className: "sky-label" }).addTo(layer);
      }
      if (event.event === "error") throw new Error(`${data.detail} (${data.code})`);
      if (event.event === "done") {
        done = data;
        const m = data.metrics;
        note(`done: ${data.status}, flew ${m.length_m.toFixed(0)} m, min separation ${m.min_separation_m === null ? "-" : m.min_separation_m.toFixed(1)} m, ${m.replans} replans, ${m.collisions} collisions`, "done");
      }
    }
    if (done) await animate(done, movers, layer, page);
    say(done ? `Replanning run: ${done.status}.` : "The stream ended early.", !done);
  } catch (error) {
    say(error.message, true);
  } finally {
    state.replaying = false;
    $("replay").disabled = false;
  }
}

function animate(done, movers, layer, { line, toLatLng }) {
  // Plays the flown path and the movers at 12 times their speed.
  const w = done.waypoints, end = w[w.length - 1].t;
  line(w.map((p) => [p.x, p.y]), "#0b8043", { weight: 3, className: "sky-flown" }).addTo(layer);
  const uav = L.circleMarker(toLatLng([w[0].x, w[0].y]), { radius: 7, color: "#fff", weight: 2, fillColor: "#0b8043", fillOpacity: 1, className: "sky-uav" }).addTo(layer);
  const dots = movers.map((m) => L.circleMarker(toLatLng(trackAt(m, 0)), { radius: 6, color: "#fff", weight: 2, fillColor: "#d93025", fillOpacity: 1, className: "sky-mover" })
    .bindTooltip(m.id, { permanent: true, direction: "top", className: "sky-label" }).addTo(layer));
  return new Promise((resolve) => {
    const began = performance.now();
    const frame = (now) => {
      const t = Math.min(end, ((now - began) / 1000) * 12);
      uav.setLatLng(toLatLng(positionAt(w, t)));
      movers.forEach((m, i) => dots[i].setLatLng(toLatLng(trackAt(m, t))));
      $("map").dataset.playedS = t.toFixed(1);
      if (t < end) requestAnimationFrame(frame); else resolve();
    };
    requestAnimationFrame(frame);
  });
}
