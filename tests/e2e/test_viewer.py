"""The web viewer in a real browser: Debian's chromium, headless, driven by playwright."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ROOT = Path(__file__).resolve().parents[2]
TIMEOUT_MS = 120_000


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    if shutil.which(CHROMIUM) is None:
        pytest.skip(f"{CHROMIUM} is missing: apt-get install -y chromium (.ci/run does)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield launched
        launched.close()


@pytest.fixture
def page(browser, server) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1500, "height": 900})
    opened = context.new_page()
    opened.set_default_timeout(TIMEOUT_MS)
    errors: list[str] = []
    opened.on("pageerror", lambda error: errors.append(str(error)))
    opened.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    opened.goto(server + "/")
    opened.errors = errors  # a test that expects a failed request removes its message
    yield opened
    context.close()
    assert not errors, errors


def _click_at(page, point: tuple[float, float]) -> None:
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(point))
    page.mouse.click(spot["x"], spot["y"])


def _metrics(page) -> dict[str, list[str]]:
    rows = page.locator("#metrics tbody tr")
    return {
        rows.nth(i).get_attribute("data-algorithm"): rows.nth(i).locator("td").all_inner_texts()
        for i in range(rows.count())
    }


def test_plan_on_the_demo_map_by_clicking(page, tmp_path):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    assert page.locator("path.sky-obstacle").count() > 50
    _click_at(page, (8, 8))
    _click_at(page, (392, 388))
    page.wait_for_selector("path.sky-path")
    page.wait_for_selector("#metrics:not([hidden])")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    metrics = _metrics(page)
    assert metrics["astar_apf"][1] == "reached" and metrics["astar"][1] == "reached"
    assert float(metrics["astar_apf"][3]) >= 1.1  # min clearance, metres
    assert page.locator("path.sky-baseline-astar").count() == 1
    assert page.locator("path.sky-clearance").count() == 1
    assert "smallest clearance" in page.locator(".sky-label").inner_text()
    shot = tmp_path / "viewer-demo.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 10_000
    print(f"screenshot: {shot}")
    page.click("#replay")  # a replanning run from the stream, played back
    page.wait_for_selector("#events li.done")
    assert page.locator("#events li.plan").count() == 1
    replans = page.locator("#events li.replan")
    assert replans.count() >= 1 and " for courier " in replans.first.inner_text()
    assert page.locator("path.sky-replan").count() == replans.count()
    assert "done: reached" in page.locator("#events li.done").inner_text()
    page.wait_for_function(
        "document.getElementById('status').textContent.startsWith('Replanning run')"
    )
    assert page.locator("path.sky-mover").count() == 2 and page.locator("path.sky-uav").count() == 1
    shot = tmp_path / "viewer-replay.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_upload_a_geojson_map_and_plan_in_lon_lat(page, tmp_path):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(ROOT / "docs" / "district.geojson"))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")
    page.wait_for_function(
        "document.getElementById('status').textContent.startsWith('31 obstacles')"
    )
    _click_at(page, (9.990181, 53.545109))
    _click_at(page, (9.993961, 53.547261))
    page.wait_for_selector("path.sky-path")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    assert _metrics(page)["astar_apf"][1] == "reached"
    shot = tmp_path / "viewer-geojson.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_a_problem_is_shown_not_thrown(page):
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    _click_at(page, (8, 8))
    _click_at(page, (50, 50))  # inside a building
    page.wait_for_selector("#status.error")
    assert "(goal_in_obstacle)" in page.locator("#status").inner_text()
    expected = "Failed to load resource: the server responded with a status of 422"
    page.errors[:] = [error for error in page.errors if not error.startswith(expected)]


def test_a_city_of_20000_buildings_draws_what_is_in_view(page, tmp_path):
    # 3 x 3 km (a city: 9,000,000 cells), 20,164 huts of 6 x 6 m on a 21 m pitch
    huts = [
        {"polygon": [[x, y], [x + 6, y], [x + 6, y + 6], [x, y + 6]]}
        for x in range(10, 2990, 21)
        for y in range(10, 2990, 21)
    ]
    city = tmp_path / "city.json"
    city.write_text(json.dumps({"bounds": [0, 0, 3000, 3000], "obstacles": huts}))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(city))
    page.wait_for_function(
        f"document.getElementById('status').textContent.startsWith('{len(huts)} obstacles, ')"
    )
    drawn = page.evaluate("window.skyrouteViewer.state.drawn")
    assert 0 < drawn <= 15000 and "left out: zoom in" in page.locator("#status").inner_text()
    assert page.locator("path.sky-obstacle").count() == 0  # one canvas, no SVG path per hut
    _click_at(page, (5, 5))
    _click_at(page, (2000, 1500))
    page.wait_for_selector("path.sky-path")
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")
    assert _metrics(page)["astar_apf"][1] == "reached"
    assert "smallest clearance" in page.locator(".sky-label").inner_text()
    page.evaluate("window.skyrouteViewer.state.leaflet.setView([1500, 2000], 2)")  # zoomed in
    page.wait_for_function("window.skyrouteViewer.state.drawn < 1000")
    shot = tmp_path / "viewer-city.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")
