"""The web viewer draws the zones a map's zone file brought, in a real browser.

A local map with an origin carries an ED-318 zone file: a circle from 60 m to 120 m and a zone
from the ground, with hours and a name, that needs an authorisation, and a CONDITIONAL zone
(a soft zone, drawn dotted in amber). The circle is drawn as its circle, the polygon as its
polygon, each coloured by its floor from the legend, with its restriction, heights and hours in
the tooltip; a plan at 40 m passes under the circle, and its height profile shows it. On a
GeoJSON map the same circle is drawn in lon/lat. Debian's chromium, headless.
"""

from __future__ import annotations

import pytest

from tests.e2e.viewer_page import (
    box,
    centre,
    colour_for,
    drawn,
    ground_zone_colour,
    legend,
    plan_by_clicking,
    tooltip_says,
    upload,
)
from tests.e2e.zone_file_docs import circle, layer, lonlat, origin, polygon, zone, zone_file

CIRCLE_CENTRE, CIRCLE_RADIUS_M = (60.0, 60.0), 25.0  # local metres
GROUND_BOX = (120.0, 80.0, 180.0, 110.0)  # beside the line y = 60
HOURS = [{"startDateTime": "2027-01-15T10:00:00Z", "endDateTime": "2027-01-15T12:00:00Z"}]
ZONES = zone_file(
    zone("HH-CLINIC", "PROHIBITED", circle(CIRCLE_CENTRE, CIRCLE_RADIUS_M, layer(60, 120))),
    zone(
        "HH-YARD",
        "REQ_AUTHORIZATION",
        polygon(box(*GROUND_BOX), layer(0, 400, "ft")),
        name=[{"lang": "en-GB", "text": "Crane yard"}],
        limitedApplicability=HOURS,
    ),
    zone("HH-NOTE", "CONDITIONAL", polygon([(5, 5), (9, 5), (9, 9)], layer(0, 50))),
)
SHED = box(140, 10, 150, 20)
EAST_OF_CENTRE = (CIRCLE_CENTRE[0] + CIRCLE_RADIUS_M, CIRCLE_CENTRE[1])
MAP = {
    "bounds": [0, 0, 200, 120],
    "origin": origin(),
    "obstacles": [{"id": "shed", "polygon": SHED, "height_m": 8}],
    "zone_files": [{"format": "ed318", "document": ZONES}],
}


def _page_point(page, point: tuple[float, float]) -> tuple[float, float]:
    spot = page.evaluate("(p) => window.skyrouteViewer.pagePoint(p)", list(point))
    return spot["x"], spot["y"]


def _element_box(page, zone_id: str) -> dict[str, float]:
    return page.locator(f'path.sky-obstacle[data-obstacle-id="{zone_id}"]').bounding_box()


def _assert_drawn_as_circle(page, zone_id: str, middle, east) -> None:
    """The zone's element is a circle round ``middle`` through ``east`` (the map's frame)."""
    assert "sky-circle" in page.get_attribute(f'[data-obstacle-id="{zone_id}"]', "class")
    drawn_box = _element_box(page, zone_id)
    x, y = _page_point(page, middle)
    east_x, _ = _page_point(page, east)
    assert centre(drawn_box) == pytest.approx((x, y), abs=1.5)
    assert drawn_box["width"] == pytest.approx(2 * (east_x - x), abs=2.5)
    assert drawn_box["height"] == pytest.approx(drawn_box["width"], abs=1.5)


def test_a_zone_files_circle_and_ground_zone_are_drawn_by_floor_with_their_terms(page, tmp_path):
    upload(page, tmp_path / "zoned.json", MAP)
    page.wait_for_function(
        "document.getElementById('status').textContent.startsWith('4 obstacles')"
    )
    status = page.locator("#status").inner_text()
    assert "3 of them from its zone files" in status
    assert "left out" not in status  # the CONDITIONAL one is read, as a soft zone
    # the circle as a circle: its box is the published radius round the published centre
    _assert_drawn_as_circle(page, "HH-CLINIC", CIRCLE_CENTRE, EAST_OF_CENTRE)
    # the ground zone as its polygon, corner to corner
    yard = _element_box(page, "HH-YARD")
    min_x, min_y, max_x, max_y = GROUND_BOX
    left, top = _page_point(page, (min_x, max_y))  # north-west: the page's y grows southwards
    right, bottom = _page_point(page, (max_x, min_y))
    assert (yard["x"], yard["y"]) == pytest.approx((left, top), abs=1.5)
    assert (yard["x"] + yard["width"], yard["y"] + yard["height"]) == pytest.approx(
        (right, bottom), abs=1.5
    )
    # distinguished by floor, in the legend's colours
    zones = legend(page, "zone")
    assert drawn(page, "HH-CLINIC")["fill"] == colour_for(zones, 60)
    assert drawn(page, "HH-YARD")["fill"] == ground_zone_colour(page) != colour_for(zones, 60)
    assert drawn(page, "HH-YARD")["dash"] and not drawn(page, "HH-CLINIC")["dash"]  # hours
    # the soft zone apart from both: its own class and its own dash, though it has no hours
    assert "sky-soft" in page.get_attribute('[data-obstacle-id="HH-NOTE"]', "class")
    soft_dash = drawn(page, "HH-NOTE")["dash"]
    assert soft_dash and soft_dash != drawn(page, "HH-YARD")["dash"]
    tooltip_says(
        page,
        "HH-NOTE",
        "soft zone (weight 1) HH-NOTE (CONDITIONAL, zone file 0): from 0 m (the ground) to 50 m; "
        "at every time",
    )
    tooltip_says(
        page,
        "HH-CLINIC",
        "no-fly zone HH-CLINIC (PROHIBITED, zone file 0): from 60 m to 120 m; at every time",
    )
    tooltip_says(
        page,
        "HH-YARD",
        'no-fly zone HH-YARD "Crane yard" (REQ_AUTHORIZATION, zone file 0): from 0 m (the '
        "ground) to 121.9 m; active 2027-01-15 10:00 to 12:00 UTC",
    )
    # a plan at 40 m flies under the circle: its profile shows it from its floor up
    page.fill("#level", "40")
    plan_by_clicking(page, (10, 60), (190, 60))
    page.wait_for_selector("#profile-box:not([hidden])")
    under = page.locator('rect.sky-profile-obstacle[data-id="HH-CLINIC"]')
    along = CIRCLE_CENTRE[0] - 10  # metres from the start to the circle's centre
    assert float(under.get_attribute("data-from-m")) == pytest.approx(
        along - CIRCLE_RADIUS_M, abs=0.1
    )
    assert float(under.get_attribute("data-to-m")) == pytest.approx(
        along + CIRCLE_RADIUS_M, abs=0.1
    )
    shot = tmp_path / "viewer-zone-files.png"
    page.screenshot(path=str(shot))
    print(f"screenshot: {shot}")


def test_a_geojson_maps_zone_file_circle_is_drawn_in_lon_lat(page, tmp_path):
    shed = {
        "type": "Feature",
        "id": "shed",
        "properties": {"building": "yes", "height": 8},
        "geometry": {"type": "Polygon", "coordinates": [[lonlat(x, y) for x, y in SHED]]},
    }
    west, south = lonlat(0, 0)
    east, north = lonlat(200, 120)
    document = {
        "type": "FeatureCollection",
        "features": [shed],
        "bbox": [west, south, east, north],
        "zone_files": MAP["zone_files"],
    }
    upload(page, tmp_path / "zoned.geojson", document)
    page.wait_for_function(
        "document.getElementById('status').textContent.startsWith('4 obstacles')"
    )  # the shed and the three zones, the soft one among them
    _assert_drawn_as_circle(page, "HH-CLINIC", lonlat(*CIRCLE_CENTRE), lonlat(*EAST_OF_CENTRE))
    assert drawn(page, "HH-CLINIC")["fill"] == colour_for(legend(page, "zone"), 60)
    tooltip_says(page, "HH-CLINIC", "(PROHIBITED, zone file 0): from 60 m to 120 m")
