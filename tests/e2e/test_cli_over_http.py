"""``skyroute ... --url`` against uvicorn on 127.0.0.1: from this checkout, and installed alone.

The client-only distribution (``clients/pyproject.toml``) is built as a wheel and installed in
a clean virtualenv with its dependencies (httpx) and nothing else: no planner, service, numpy.
Its ``skyroute`` command plans and replays over HTTP, and the commands that need the planner
say how to install it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import uuid
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

import pytest

from clients.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
COMMAND_TIMEOUT_S = 300.0  # each subprocess; a loaded 2-core machine is slow, never endless


def test_plan_against_a_server_with_url(server, capsys):
    code = main(["plan", "demo", "--start", "8,8", "--goal", "392,388", "--url", server])
    out = capsys.readouterr().out
    assert code == 0 and out.splitlines()[1].split()[:2] == ["astar_apf", "reached"]


def _clean_env() -> dict[str, str]:
    """This environment without anything that would let the venv find this checkout."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


def _run(*command: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(part) for part in command],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=_clean_env(),
        timeout=COMMAND_TIMEOUT_S,
    )


@pytest.fixture(scope="module")
def client_alone(tmp_path_factory) -> Callable[..., subprocess.CompletedProcess[str]]:
    """Run the ``skyroute`` of a new virtualenv that holds the client wheel and httpx only."""
    home = tmp_path_factory.mktemp("client-alone")
    source = home / "clients"
    shutil.copytree(ROOT / "clients", source, ignore=shutil.ignore_patterns("__pycache__"))
    wheel_command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation"]
    built = _run(*wheel_command, "-q", "-w", home, source, cwd=home)
    assert built.returncode == 0, built.stderr
    (wheel,) = home.glob("skyroute_client-*.whl")
    made = _run(sys.executable, "-m", "venv", home / "venv", cwd=home)
    assert made.returncode == 0, made.stderr
    python = home / "venv" / "bin" / "python"
    installed = _run(python, "-m", "pip", "install", "-q", wheel, cwd=home)
    assert installed.returncode == 0, installed.stderr
    probe = "import importlib.util as u; print([m for m in ('planner', 'numpy') if u.find_spec(m)])"
    assert _run(python, "-c", probe, cwd=home).stdout.strip() == "[]"

    def skyroute(*argv: str | Path) -> subprocess.CompletedProcess[str]:
        return _run(home / "venv" / "bin" / "skyroute", *argv, cwd=home)

    return skyroute


def test_the_client_alone_answers_help(client_alone):
    done = client_alone("--help")
    assert done.returncode == 0, done.stderr
    assert "usage: skyroute" in done.stdout and "replay" in done.stdout
    assert "6  a part the command needs is not installed" in done.stdout


def test_the_client_alone_plans_with_url(client_alone, server, tmp_path):
    plan_file, svg = tmp_path / "plan.json", tmp_path / "plan.svg"
    options = "--start 8,8 --goal 392,388 --compare astar".split()
    done = client_alone("plan", "demo", *options, "--url", server, "-o", plan_file, "--svg", svg)
    assert done.returncode == 0, done.stderr
    rows = {line.split()[0]: line.split()[1] for line in done.stdout.splitlines()[1:3]}
    assert rows == {"astar_apf": "reached", "astar": "reached"}
    answer = json.loads(plan_file.read_text())
    assert answer["reached"] and len(answer["waypoints"]) >= 2
    cruise = answer["metrics"]["cruise_m"]  # the demo map has heights: the plan flies at one
    assert answer["waypoints"][0] == {"x": 8.0, "y": 8.0, "t": 0.0, "z": cruise}  # z kept
    assert answer["waypoints"][-1]["x"] == 392 and answer["waypoints"][-1]["y"] == 388
    assert svg.read_text().startswith("<svg") and f"drew {svg}" in done.stdout


def test_the_client_alone_replays_with_url(client_alone, server):
    done = client_alone("replay", ROOT / "docs" / "crossing.json", "--url", server)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[2] == "plan" and "waypoints, arrival at" in lines[0]
    replans = [line for line in lines if line.split()[2:3] == ["replan"]]
    assert replans and "courier: predicted" in replans[0]
    assert lines[-1].startswith("  done    reached: flew ") and "0 collisions" in lines[-1]


@pytest.mark.parametrize(
    ("argv", "what"),
    [
        (["demo"], "skyroute demo needs the full skyroute package"),
        (["serve", "--port", "0"], "skyroute serve needs the full skyroute package"),
        (
            ["plan", "demo", "--start", "8,8", "--goal", "392,388"],
            "planning in this process (without --url) needs the full skyroute package",
        ),
    ],
)
def test_the_client_alone_says_how_to_install_the_planner(client_alone, argv, what):
    done = client_alone(*argv)
    assert done.returncode == 6 and done.stdout == ""
    assert done.stderr.startswith(f"skyroute: {what}") and done.stderr.count("\n") == 1
    assert "pip install skyroute" in done.stderr and "pip install -e ." in done.stderr
    assert "Traceback" not in done.stderr


def _extent(origin: dict[str, float], start_s: float) -> dict:
    """An F3548 Volume4D some 10..50 m east and north of the origin, 50..80 m W84, 5 minutes."""
    corners = ((0.00015, 0.0001), (0.0007, 0.0001), (0.0007, 0.00045), (0.00015, 0.00045))
    vertices = [{"lng": origin["lon"] + a, "lat": origin["lat"] + b} for a, b in corners]

    def moment(unix_s: float) -> dict[str, str]:
        text = datetime.fromtimestamp(unix_s, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
        return {"value": text, "format": "RFC3339"}

    return {
        "volume": {
            "outline_polygon": {"vertices": vertices},
            "altitude_lower": {"value": 50.0, "reference": "W84", "units": "M"},
            "altitude_upper": {"value": 80.0, "reference": "W84", "units": "M"},
        },
        "time_start": moment(start_s),
        "time_end": moment(start_s + 300),
    }


def test_the_client_alone_keeps_intents_with_url(client_alone, server, tmp_path):
    origin = {"lon": 9.9937, "lat": 53.5511}
    square = tmp_path / "square.json"  # a map of this test alone: its airspace starts empty
    square.write_text(json.dumps({"bounds": [0, 0, 80, 60], "origin": origin}))
    extents = tmp_path / "extents.json"
    extents.write_text(json.dumps([_extent(origin, round(time.time()) + 600)]))
    made = client_alone(
        "intents", "create", square, "--extents", extents, "--json", "--url", server
    )
    assert made.returncode == 0, made.stderr
    intent = json.loads(made.stdout)
    assert (intent["version"], intent["state"], intent["waypoints"]) == (1, "Accepted", [])
    map_id, intent_id = intent["map_id"], intent["intent_id"]
    again = client_alone("intents", "create", map_id, "--extents", extents, "--url", server)
    assert again.returncode == 4 and "(intent_conflict)" in again.stderr
    listed = client_alone("intents", "list", map_id, "--url", server)
    assert listed.returncode == 0, listed.stderr
    header, row = listed.stdout.splitlines()
    assert header.split()[:2] == ["intent_id", "state"]
    assert row.split()[:4] == [intent_id, "Accepted", "0", "1"]
    ovn = ["--ovn", intent["ovn"]]
    changed = client_alone(
        "intents", "update", map_id, intent_id, *ovn, "--state", "Activated", "--url", server
    )
    assert changed.returncode == 0, changed.stderr
    fields = dict(line.split(":", 1) for line in changed.stdout.splitlines())
    assert fields["state"].strip() == "Activated" and fields["version"].strip() == "2"
    stale = client_alone("intents", "delete", map_id, intent_id, *ovn, "--url", server)
    assert stale.returncode == 4 and "(stale_ovn)" in stale.stderr
    area = tmp_path / "area.json"
    centre = {"lng": origin["lon"] + 0.0004, "lat": origin["lat"] + 0.0003}
    circle = {"center": centre, "radius": {"value": 5.0, "units": "M"}}
    area.write_text(json.dumps({"volume": {"outline_circle": circle}}))
    found = client_alone("intents", "query", map_id, "--area", area, "--url", server)
    assert found.returncode == 0 and found.stdout.splitlines()[1].split()[0] == intent_id
    shown = client_alone("intents", "show", map_id, intent_id, "--url", server)
    ovn = dict(line.split(":", 1) for line in shown.stdout.splitlines())["ovn"].strip()
    gone = client_alone("intents", "delete", map_id, intent_id, "--ovn", ovn, "--url", server)
    assert gone.returncode == 0 and gone.stdout.strip() == f"deleted {intent_id}"
    empty = client_alone("intents", "list", map_id, "--url", server)
    assert empty.stdout.splitlines()[1:] == []


def test_a_refused_update_takes_its_suggestion_with_url(server, capsys, tmp_path):
    def skyroute(*argv: str | Path) -> tuple[int, str, str]:
        code = main([*(str(part) for part in argv), "--url", server])
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    square = tmp_path / "square.json"  # a map of this test alone: its airspace starts empty
    corner = {"id": uuid.uuid4().hex, "polygon": [[0, 0], [1, 0], [1, 1], [0, 1]]}
    square.write_text(json.dumps({"bounds": [0, 0, 200, 200], "obstacles": [corner]}))
    east, aside = tmp_path / "east.json", tmp_path / "aside.json"
    east.write_text(json.dumps([{"x": 5, "y": 100, "t": 0}, {"x": 195, "y": 100, "t": 19}]))
    aside.write_text(json.dumps([{"x": 5, "y": 20, "t": 0}, {"x": 195, "y": 20, "t": 19}]))
    departure = ["--departure-at", str(round(time.time()) + 60), "--json"]
    code, out, err = skyroute("intents", "create", square, "--waypoints", east, *departure)
    assert code == 0, err
    map_id = json.loads(out)["map_id"]
    code, out, err = skyroute("intents", "create", map_id, "--waypoints", aside, *departure)
    assert code == 0, err
    mine = json.loads(out)
    onto_east = ["intents", "update", map_id, mine["intent_id"], "--ovn", mine["ovn"]]
    onto_east += ["--waypoints", east, *departure]
    code, out, err = skyroute(*onto_east)
    assert code == 4 and "(intent_conflict)" in err and out == ""
    code, out, err = skyroute(*onto_east, "--take-suggestion")
    assert code == 0 and "making the change of the suggestion" in err, err
    changed = json.loads(out)
    assert (changed["intent_id"], changed["version"]) == (mine["intent_id"], 2)
    assert {point["z_m"] for point in changed["waypoints"]} == {45.0}  # the level above east's
