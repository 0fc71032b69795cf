"""Every file in examples/ is named in the README, and every README curl line works on the app.

The curl lines of the README's "Examples" section are parsed (path and body file) and sent to
the real app; each answer is checked for success in its own terms (reached, no failed pair,
the file's media type, a stream that ends in ``done``, no conflict).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
README = (ROOT / "README.md").read_text()
_CURL = re.compile(r"^curl (?:-\w+ )*localhost:8000(/\S+) .*-d @(\S+)$")


def _section(title: str) -> str:
    start = README.index(f"## {title}\n")
    end = README.find("\n## ", start + 1)
    return README[start : end if end != -1 else None]


def _curl_lines() -> list[tuple[str, str]]:
    (block,) = re.findall(r"```bash\n(.*?)```", _section("Examples"), flags=re.S)
    lines = [line for line in block.splitlines() if line.strip()]
    parsed = [_CURL.match(line) for line in lines]
    assert all(parsed), [line for line, match in zip(lines, parsed, strict=True) if not match]
    return [(match[1], match[2]) for match in parsed if match]


CURLS = _curl_lines()
SESSION = "examples/requests/session-start.json"  # a WebSocket message: no curl line


def _load(name: str) -> Any:
    return json.loads((ROOT / name).read_text())


def test_every_example_file_is_named_in_the_readme_and_sent_by_a_test():
    files = {str(p.relative_to(ROOT)) for p in EXAMPLES.rglob("*") if p.is_file()}
    sent = {body for _, body in CURLS} | {SESSION}
    assert files == sent
    section = _section("Examples")
    for name in files:
        assert name.removeprefix("examples/") in section, name


def test_the_inline_maps_are_the_sample_maps():
    # plan.json and plan-lonlat.json carry the sample maps inline: they may not drift apart.
    assert _load("examples/requests/plan.json")["map"] == _load("examples/maps/yard.json")
    harbour = _load("examples/maps/harbour.geojson")
    assert _load("examples/requests/plan-lonlat.json")["map"] == harbour


def _check_plan(answer: dict[str, Any], body: dict[str, Any]) -> None:
    assert answer["reached"] and answer["status"] == "reached"
    assert set(answer["baselines"]) == set(body.get("compare", []))
    assert all(b["reached"] for b in answer["baselines"].values())
    expected_frame = "wgs84" if body["map"].get("type") == "FeatureCollection" else "local"
    assert answer["frame"] == expected_frame


def _check(path: str, name: str, body: dict[str, Any], response: Any) -> None:
    assert response.status_code in (200, 201), response.text
    if path == "/v1/maps":
        assert len(response.json()["map_id"]) == 64
    elif path == "/v1/plan" and "format" in body:
        media = {
            "geojson": "application/geo+json",
            "qgc_plan": "application/json",
            "wpl": "text/plain",
        }[body["format"]]
        assert response.headers["content-type"].startswith(media)
        assert "attachment; filename=" in response.headers["content-disposition"]
        if body["format"] == "geojson":
            lon, lat, z = response.json()["geometry"]["coordinates"][0]
            assert 9.9 < lon < 10.1 and 53.5 < lat < 53.6  # WGS84, the demo's georeference
            assert z == body.get("uav", {}).get("cruise_altitude_m", 30.0)  # a flat plan
    elif path == "/v1/plan":
        _check_plan(response.json(), body)
    elif path == "/v1/plan/batch":
        answer = response.json()
        assert (answer["succeeded"], answer["failed"]) == (len(body["pairs"]), 0)
    elif path == "/v1/replan/stream":
        events = re.findall(r"^event: (\w+)$", response.text, flags=re.M)
        assert events[0] == "plan" and events[-1] == "done", events
        done = response.text.rsplit("data:", 1)[1].splitlines()[0]
        assert json.loads(done)["status"] == "reached"
    elif path == "/v1/fleet/plan":
        answer = response.json()
        assert (answer["planned"], answer["failed"], answer["conflicts"]) == (3, 0, 0)
    elif path.startswith("/v1/airspace/"):
        assert response.json()["intent_id"]
    else:
        raise AssertionError(f"no check for {path} ({name})")


@pytest.mark.parametrize(("path", "name"), CURLS, ids=[name for _, name in CURLS])
def test_each_readme_curl_line_succeeds(client, path, name):
    body = _load(name)
    response = client.post(path, json=body)
    try:
        _check(path, name, body, response)
    finally:
        if path.startswith("/v1/airspace/") and response.status_code == 201:
            client.delete(f"{path}/{response.json()['intent_id']}")  # leave the airspace free


def test_the_session_start_message_opens_a_session(client):
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json(_load(SESSION))
        reply = ws.receive_json()
    assert reply["type"] == "plan", reply
    assert reply["plan"]["waypoints"][0] == {"x": 8.0, "y": 8.0, "t": 0.0}
