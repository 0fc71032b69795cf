"""The web viewer's page as the browser tests drive it: where to click, what the page shows.

Points are in the map's frame and found on the page through ``window.skyrouteViewer``; the
legend, an obstacle's fill and dash and the metrics table are read from the page's elements.
The browser and the page are the fixtures ``browser`` and ``page`` of the folder's conftest.py.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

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
TIMEOUT_MS = 120_000
# every loaded tile faded in (Leaflet fades a tile in over 200 ms): a JavaScript expression
TILES_SHOWN = (
    "[...document.querySelectorAll('.leaflet-tile-loaded')].every((t) => t.style.opacity === '1')"
)


def box(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    """A rectangle's ring, corner by corner."""
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def click_at(page, point: tuple[float, float]) -> None:
    """Click the page where the map shows this point of the map's frame."""
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(point))
    page.mouse.click(spot["x"], spot["y"])


def set_view(page, latlng: tuple[float, float], zoom: int) -> None:
    """Move the map there at once (no animation); nothing comes back to serialise.

    ``setView`` returns the Leaflet map: evaluated as an expression, playwright would copy its
    whole object graph (20 s on a city).
    """
    script = (
        "([c, z]) => void window.skyrouteViewer.state.leaflet.setView(c, z, { animate: false })"
    )
    page.evaluate(script, [list(latlng), zoom])


def hover_at(page, point: tuple[float, float]) -> None:
    """Move the mouse to where the map shows this point."""
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(point))
    page.mouse.move(spot["x"], spot["y"])


def upload(page, path: Path, document: dict[str, Any]) -> None:
    """Write the map document to ``path`` and upload it; wait until it is registered."""
    path.write_text(json.dumps(document))
    page.wait_for_function("document.getElementById('status').textContent.includes('obstacles')")
    page.set_input_files("#upload", str(path))
    page.wait_for_function("document.getElementById('map-choice').value.length === 64")


def plan_by_clicking(page, start: tuple[float, float], goal: tuple[float, float]) -> None:
    """Click a start and a goal; wait for the path and the three rows of metrics."""
    click_at(page, start)
    click_at(page, goal)
    page.wait_for_selector("path.sky-path", state="attached")  # a straight path has no height
    page.wait_for_function("document.querySelectorAll('#metrics tbody tr').length === 3")


def centre(box: dict[str, float]) -> tuple[float, float]:
    """The centre of a bounding box, page pixels."""
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def legend(page, kind: str) -> list[tuple[float, float, str]]:
    """The legend's bands for ``building`` or ``zone``: (min, max, colour), as the page shows."""
    script = f"""[...document.querySelectorAll('#legend ul[data-kind={kind}] li[data-min]')]
        .map((li) => [Number(li.dataset.min), Number(li.dataset.max), li.dataset.colour])"""
    return [tuple(band) for band in page.evaluate(script)]


def colour_for(bands: list[tuple[float, float, str]], height: float) -> str:
    (colour,) = [colour for low, high, colour in bands if low <= height < high]
    return colour.lower()


def wall_colour(page) -> str:
    """The legend's colour of a building without a height (a wall)."""
    return page.get_attribute("#legend li[data-wall]", "data-colour").lower()


def ground_zone_colour(page) -> str:
    """The legend's colour of a zone from the ground up."""
    return page.get_attribute("#legend li[data-ground]", "data-colour").lower()


def tooltip_says(page, obstacle_id: str, says: str) -> None:
    """Hover the obstacle's element; wait until a tooltip holds ``says``."""
    page.hover(f'path.sky-obstacle[data-obstacle-id="{obstacle_id}"]')
    page.wait_for_function(
        "(says) => [...document.querySelectorAll('.leaflet-tooltip')]"
        ".some((t) => t.textContent.includes(says))",
        arg=says,
    )


def drawn(page, obstacle_id: str) -> dict[str, str | None]:
    """An SVG-drawn obstacle's fill and dash, read from its element."""
    element = page.locator(f'path.sky-obstacle[data-obstacle-id="{obstacle_id}"]')
    return {
        "fill": element.get_attribute("fill").lower(),
        "dash": element.get_attribute("stroke-dasharray"),
    }


def metrics_of(page) -> dict[str, list[str]]:
    """The metrics table by algorithm: each row's cells as the page shows them."""
    rows = page.locator("#metrics tbody tr")
    return {
        rows.nth(i).get_attribute("data-algorithm"): rows.nth(i).locator("td").all_inner_texts()
        for i in range(rows.count())
    }
