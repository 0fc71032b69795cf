"""The web viewer on a city of 300,000 buildings: first draw, frame times, JS heap, bytes.

::

    python -m bench.suites.viewer_scale                      # 300,000+ buildings, both ways
    python -m bench.suites.viewer_scale --buildings 40000 --frames 30   # a smoke run

The city is the mirrored Hamburg city (:mod:`bench.scenarios.mirrored_city`: copies of
``hamburg_2km2``, every other one mirrored), as many copies as make ``--buildings``; it is
registered gzip on uvicorn (one worker, 127.0.0.1) and opened in Debian's chromium, headless,
at ``/?map=<id>`` (the viewer GETs the map's document), once as the viewer draws it (canvas
tiles, a coarse raster of the whole city when zoomed out) and once with ``&draw=layers`` (the
buildings as Leaflet canvas layers, the largest in view up to a cap, redrawn at every move: the
way before tiles). Measured in the page: the time from navigation to the first full draw (every
tile of the view drawn, or the layers), then the frame times (requestAnimationFrame timestamps)
while the page pans across the city one step a frame at a few zoom levels (the whole city in
view, then 4, 16 and 64 times closer) and zooms in and out in quarter steps; the JS heap (CDP
``Performance.getMetrics``) after the first draw and at the end; the bytes the page downloaded
(resource timing). Prints Markdown.
"""

from __future__ import annotations

import argparse
import gzip
import http.client
import json
import math
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.common.datasets import data_root, load_footprints
from bench.common.markdown import num, table
from bench.common.service_process import Server, start_server
from bench.scenarios.mirrored_city import MirroredCity, mirrored_city
from bench.suites.city import DISTRICT

__all__ = ["main"]

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-sync"]
VIEWPORT = {"width": 1500, "height": 900}
ZOOMS_IN = (0, 2, 4, 6)  # zoom levels past the whole city's: 1, 4, 16 and 64 times closer
PAN_PX = 24  # a pan step, pixels per frame
DRAW_TIMEOUT_MS = 900_000

# In the page: one view a frame (setView without animation), the frames' timestamps back.
SWEEP = """async ({views}) => {
  const map = window.skyrouteViewer.state.leaflet, stamps = [];
  for (const [lat, lng, zoom] of views) {
    await new Promise((next) => requestAnimationFrame((t) => { stamps.push(t); next(); }));
    map.setView([lat, lng], zoom, { animate: false });
  }
  await new Promise((next) => requestAnimationFrame((t) => { stamps.push(t); next(); }));
  return stamps.slice(1).map((t, i) => t - stamps[i]);
}"""

DRAWN = """() => { const s = window.skyrouteViewer && window.skyrouteViewer.state;
  if (!s || !s.zonesInView) return false;
  return s.city ? s.city.counts().pending === 0 && s.drawn + s.dots + s.rasterTiles > 0
    : s.drawn > 0; }"""

BYTES = """() => performance.getEntriesByType("resource").concat(performance.getEntriesByType(
  "navigation")).map((e) => [e.name, e.transferSize, e.encodedBodySize, e.responseEnd])"""


def city_of(root: Path, buildings: int) -> MirroredCity:
    """The mirrored city with at least ``buildings`` buildings (whole copies of the district)."""
    district = load_footprints(root, DISTRICT)
    copies = math.ceil(math.sqrt(buildings / len(district.obstacles)))
    min_x, min_y, max_x, max_y = district.bounds
    side_km = (copies - 0.5) * max(max_x - min_x, max_y - min_y) / 1000
    return mirrored_city(district, side_km)


def register(server: Server, city: MirroredCity) -> tuple[str, float, int]:
    """POST the city gzip: its map id, the seconds it took and the JSON's bytes."""
    obstacles = [
        {"id": o.id, "polygon": [list(p) for p in o.geometry.exterior.coords[:-1]]}
        for o in city.obstacles
        if o.geometry.geom_type == "Polygon"
    ]
    raw = json.dumps({"bounds": list(city.bounds), "obstacles": obstacles}).encode()
    headers = {"Content-Type": "application/json", "Content-Encoding": "gzip"}
    started = time.perf_counter()
    conn = http.client.HTTPConnection(server.host, server.port, timeout=900)
    try:
        conn.request("POST", "/v1/maps", body=gzip.compress(raw, 6), headers=headers)
        response = conn.getresponse()
        content = response.read()
    finally:
        conn.close()
    if response.status not in (200, 201):
        raise RuntimeError(f"POST /v1/maps answered {response.status}: {content[:300]!r}")
    return json.loads(content)["map_id"], time.perf_counter() - started, len(raw)


def sweeps(city: MirroredCity, whole_zoom: float, frames: int) -> dict[str, list[list[float]]]:
    """Per sweep, its views [lat, lng, zoom]: a pan along the city's middle at each zoom, a zoom."""
    min_x, min_y, max_x, max_y = city.bounds
    middle_y, result = (min_y + max_y) / 2, {}
    for step in ZOOMS_IN:
        zoom = whole_zoom + step
        metres = PAN_PX / 2**zoom  # CRS.Simple: 2**zoom pixels a metre
        start = min_x + (max_x - min_x) / 4 if step else min_x + (max_x - min_x) / 2
        xs = [min(start + k * metres, max_x) for k in range(frames)]
        name = f"pan, {2**step}x closer" if step else "pan, the whole city in view"
        result[name] = [[middle_y, x, zoom] for x in xs]
    middle_x = (min_x + max_x) / 2
    levels = [whole_zoom + k / 4 for k in range(4 * ZOOMS_IN[-1] + 1)]
    result["zoom in and out"] = [[middle_y, middle_x, z] for z in levels + levels[::-1]]
    return result


def _heap_mib(cdp: Any) -> float:
    metrics = {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}
    return float(metrics["JSHeapUsedSize"]) / 2**20


def _percentile(values: list[float], share: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(share * len(ordered)))]


@dataclass(frozen=True)
class PageRun:
    """One page to measure: its address, the city, frames per pan, where screenshots go."""

    url: str
    city: MirroredCity
    frames: int
    shots: Path | None = None

    def shot(self, page: Any, name: str) -> None:
        """A screenshot of the page, named after the way and the moment (if asked for)."""
        if self.shots is not None:
            way = "layers" if "draw=layers" in self.url else "tiles"
            page.screenshot(path=str(self.shots / f"{way}-{name}.png"))


def measure_page(browser: Any, run: PageRun) -> dict[str, Any]:
    """One viewer page on the city: first draw, frame times per sweep, heap and bytes."""
    page = browser.new_page(viewport=VIEWPORT)
    cdp = page.context.new_cdp_session(page)
    cdp.send("Performance.enable")
    page.goto(run.url)
    page.wait_for_function(DRAWN, polling="raf", timeout=DRAW_TIMEOUT_MS)
    first_draw_ms = page.evaluate("performance.now()")
    heap_first = _heap_mib(cdp)
    run.shot(page, "first-draw")
    whole_zoom = page.evaluate("window.skyrouteViewer.state.leaflet.getZoom()")
    frame_times = {}
    for k, (name, views) in enumerate(sweeps(run.city, whole_zoom, run.frames).items()):
        frame_times[name] = page.evaluate(SWEEP, {"views": views})
        run.shot(page, f"after-sweep-{k}")
    heap_end = _heap_mib(cdp)
    entries = page.evaluate(BYTES)
    page.close()
    map_entry = next(e for e in entries if "/v1/maps/" in e[0])
    return {
        "first_draw_s": first_draw_ms / 1e3,
        "map_fetched_s": map_entry[3] / 1e3,
        "frames": frame_times,
        "heap_mib": (heap_first, heap_end),
        "bytes": sum(e[1] for e in entries),
        "map_bytes": map_entry[2],
    }


def report(city: MirroredCity, register_s: float, json_bytes: int, runs: dict[str, Any]) -> str:
    lines = [
        f"City of {city.area_km2:.0f} km2 ({city.copies} x {city.copies} copies of {DISTRICT}), "
        f"{len(city.obstacles):,} buildings: {json_bytes / 2**20:.0f} MiB of JSON, registered "
        f"gzip in {register_s:.1f} s. Viewport {VIEWPORT['width']} x {VIEWPORT['height']}.",
        "",
    ]
    rows = [
        [
            way,
            num(run["first_draw_s"]),
            num(run["map_fetched_s"]),
            f"{run['heap_mib'][0]:.0f} / {run['heap_mib'][1]:.0f}",
            f"{run['bytes'] / 2**20:.1f}",
        ]
        for way, run in runs.items()
    ]
    headers = ["drawn as", "first draw s", "of which map fetched s", "JS heap MiB (first / end)"]
    lines += table([*headers, "downloaded MiB"], rows)
    rows = []
    for name in next(iter(runs.values()))["frames"]:
        row = [name]
        for run in runs.values():
            times = run["frames"][name]
            row += [f"{_percentile(times, 0.5):.1f}", f"{_percentile(times, 0.95):.1f}"]
        rows.append(row)
    columns = [f"{way} {q} ms" for way in runs for q in ("median", "p95")]
    lines += table(["frames while", *columns], rows)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--buildings", type=int, default=300_000)
    parser.add_argument("--frames", type=int, default=60, help="frames per pan")
    parser.add_argument("--tiles-only", action="store_true", help="skip the layers (old) way")
    parser.add_argument("--shots", type=Path, help="a folder for screenshots of each page")
    args = parser.parse_args(argv)
    root = data_root()
    if root is None or shutil.which(CHROMIUM) is None:
        raise SystemExit("needs ../shared/benchmarks and Debian's chromium")
    city = city_of(root, args.buildings)
    from playwright.sync_api import sync_playwright

    env = {"SKYROUTE_PLANNING_DEADLINE_S": "600", "SKYROUTE_WARM_UP_PROCESSES": "0"}
    ways = {"tiles": ""} if args.tiles_only else {"tiles": "", "layers (before)": "&draw=layers"}
    with (
        tempfile.TemporaryDirectory(prefix="skyroute-viewer-") as state,
        start_server(env={**env, "SKYROUTE_STATE_DIR": state}, startup_timeout_s=900) as server,
        sync_playwright() as playwright,
    ):
        map_id, register_s, json_bytes = register(server, city)
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        base = f"http://{server.host}:{server.port}/?map={map_id}"
        runs = {
            way: measure_page(browser, PageRun(base + flag, city, args.frames, args.shots))
            for way, flag in ways.items()
        }
        browser.close()
    print(report(city, register_s, json_bytes, runs))


if __name__ == "__main__":
    main()
