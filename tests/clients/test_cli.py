"""The ``skyroute`` command line, in this process (the app in-process, or uvicorn via --url)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from clients.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
DISTRICT = ROOT / "docs" / "district.geojson"
START, GOAL = "9.990181,53.545109", "9.993961,53.547261"


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_the_console_script_is_skyroute():
    for project in (ROOT / "pyproject.toml", ROOT / "clients" / "pyproject.toml"):
        scripts = tomllib.loads(project.read_text())["project"]["scripts"]
        assert scripts == {"skyroute": "clients.cli.main:main"}, project


def test_plan_a_geojson_map_to_a_plan_file_and_pictures(capsys, tmp_path):
    plan_file, svg, png = tmp_path / "route.plan", tmp_path / "route.svg", tmp_path / "route.png"
    code, out, err = _run(
        capsys,
        "plan",
        str(DISTRICT),
        "--start",
        START,
        "--goal",
        GOAL,
        "--compare",
        "astar",
        "--format",
        "qgc_plan",
        "-o",
        str(plan_file),
        "--svg",
        str(svg),
        "--png",
        str(png),
    )
    assert code == 0, err
    rows = {line.split()[0]: line.split() for line in out.splitlines()[1:3]}
    assert rows["astar_apf"][1] == "reached" and rows["astar"][1] == "reached"
    mission = json.loads(plan_file.read_text())
    assert mission["fileType"] == "Plan"
    home = mission["mission"]["plannedHomePosition"]
    assert home[:2] == pytest.approx([53.545109, 9.990181])
    picture = svg.read_text()
    assert picture.startswith("<svg") and picture.count("<polyline") >= 3
    assert "smallest clearance" in picture and "astar:" in picture and " m</text>" in picture
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_plan_that_stops_short_shows_no_flight_to_the_goal(capsys):
    # apf oscillates on the district: the exit code says it, and its row has no length or
    # flight time to compare with the others'; a note says how far it went
    options = f"--start {START} --goal {GOAL} --algorithm apf --compare astar".split()
    code, out, err = _run(capsys, "plan", str(DISTRICT), *options)
    assert code == 1, err
    header, short, reached, note = out.splitlines()
    assert short.split()[:3] == ["apf", "oscillation", "-"] and short.split()[-2] == "-"
    assert reached.split()[:2] == ["astar", "reached"] and "-" not in reached.split()
    assert note.startswith("apf stopped short of the goal (oscillation) after ")


def test_plan_json_to_stdout_reads_back_as_the_answer(capsys):
    code, out, err = _run(
        capsys,
        "plan",
        "demo",
        "--start",
        "8,8",
        "--goal",
        "392,388",
        "--algorithm",
        "astar",
        "--format",
        "json",
    )
    assert code == 0
    answer = json.loads(out)
    assert answer["algorithm"] == "astar" and answer["waypoints"][-1]["x"] == 392
    assert "astar" in err  # the figures go to stderr when the document goes to stdout


@pytest.mark.parametrize(
    ("argv", "code", "message"),
    [
        (
            ["plan", "missing.geojson", "--start", "1,1", "--goal", "2,2"],
            3,
            "missing.geojson: no such file",
        ),
        (["plan", "demo", "--start", "50,50", "--goal", "392,388"], 4, "(start_in_obstacle)"),
        (["plan", "demo", "--start", "8,8", "--goal", "9000,9000"], 4, "(goal_out_of_bounds)"),
    ],
)
def test_bad_input_is_one_line_and_an_exit_code(capsys, argv, code, message):
    status, out, err = _run(capsys, *argv)
    assert status == code
    assert err.count("\n") == 1 and err.startswith("skyroute: ") and message in err
    assert "Traceback" not in err


def test_a_bad_point_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["plan", "demo", "--start", "8", "--goal", "392,388"])
    assert caught.value.code == 2
    assert "'8' is not a point" in capsys.readouterr().err


def test_malformed_files_say_what_and_where(capsys, tmp_path):
    broken = tmp_path / "broken.geojson"
    broken.write_text('{"type": "FeatureCollection",\n "features": [}\n')
    code, _, err = _run(capsys, "plan", str(broken), "--start", "1,1", "--goal", "2,2")
    assert code == 3 and f"{broken}:2:15: not valid JSON" in err
    wrong = tmp_path / "wrong.geojson"
    feature = {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "Polygon", "coordinates": [[[9.99, 53.5], [9.991, 53.5]]]},
    }
    wrong.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    code, _, err = _run(capsys, "plan", str(wrong), "--start", "9.99,53.5", "--goal", "9.991,53.5")
    assert code == 3
    assert f"{wrong}: features[0].geometry.coordinates[0]: " in err and "(validation_error)" in err
    point = tmp_path / "point.geojson"
    point.write_text('{"type": "Feature"}')
    code, _, err = _run(capsys, "plan", str(point), "--start", "1,1", "--goal", "2,2")
    assert code == 3 and "a GeoJSON map is a FeatureCollection, not a Feature" in err


def test_batch_plans_every_pair_with_a_progress_bar(capsys, tmp_path):
    pairs = tmp_path / "pairs.json"
    pairs.write_text(
        json.dumps(
            [
                {"id": "a", "start": [8, 8], "goal": [392, 388]},
                {"id": "b", "start": [50, 50], "goal": [392, 388]},
                {"id": "c", "start": [392, 388], "goal": [8, 8]},
            ]
        )
    )
    results = tmp_path / "results.json"
    code, out, err = _run(
        capsys, "batch", "demo", str(pairs), "--chunk", "2", "--progress", "-o", str(results)
    )
    assert code == 0
    assert "[###" in err and "3/3 pairs" in err
    lines = out.splitlines()
    assert lines[0].startswith("a ") and "start_in_obstacle" in lines[1]
    assert lines[-1] == "2 planned, 1 failed"
    rows = json.loads(results.read_text())
    assert [row["index"] for row in rows] == [0, 1, 2] and rows[2]["reached"]


def test_demo_and_serve_are_subcommands(capsys):
    assert main(["demo"]) == 0
    assert "astar_apf" in capsys.readouterr().out
    with pytest.raises(SystemExit) as caught:
        main(["serve", "--help"])
    assert caught.value.code == 0 and "--workers" in capsys.readouterr().out


def test_an_unreachable_url_is_exit_code_5(capsys):
    code, _, err = _run(
        capsys, "plan", "demo", "--start", "8,8", "--goal", "392,388", "--url", "http://127.0.0.1:9"
    )
    assert code == 5 and "could not connect" in err


def test_the_installed_command_runs_as_a_program(tmp_path):
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "clients.cli.main",
            "plan",
            "demo",
            "--start",
            "8,8",
            "--goal",
            "392,388",
            "--algorithm",
            "astar",
            "--svg",
            str(tmp_path / "p.svg"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "p.svg").read_text().startswith("<svg")


def test_replay_prints_each_event_and_the_outcome(capsys):
    code, out, err = _run(capsys, "replay", str(ROOT / "docs" / "crossing.json"), "--progress")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].split()[2] == "plan" and lines[-1].startswith("  done    reached: flew ")
    replans = [line for line in lines if line.split()[2:3] == ["replan"]]
    assert replans and "courier: predicted" in replans[0] and "-> apf_detour" in replans[0]
    assert "s flown" in err  # the progress bar


def test_replay_of_a_bad_scenario_is_one_line(capsys, tmp_path):
    scenario = tmp_path / "bad.json"
    scenario.write_text('{"map_id": "demo", "start": [8, 8]}')
    code, _, err = _run(capsys, "replay", str(scenario))
    assert code == 3 and err.strip() == f"skyroute: {scenario}: 'goal' must be [x, y]"


def test_png_without_pillow_keeps_the_svg_and_says_how_to_install_it(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "PIL", None)  # import PIL fails as when it is not installed
    svg, png, plan_file = tmp_path / "p.svg", tmp_path / "p.png", tmp_path / "p.json"
    files = ["-o", str(plan_file), "--svg", str(svg), "--png", str(png)]
    options = "--start 8,8 --goal 392,388 --algorithm astar".split()
    code, out, err = _run(capsys, "plan", "demo", *options, *files)
    assert code == 6 and not png.exists()
    assert svg.read_text().startswith("<svg") and json.loads(plan_file.read_text())["reached"]
    assert out.splitlines()[1].split()[:2] == ["astar", "reached"] and f"drew {svg}" in out
    assert f"drew {png}" not in out and err.count("\n") == 1
    assert err.startswith(f"skyroute: {png}: not drawn: PNG pictures need Pillow, which is not")
    assert "pip install 'skyroute[png]'" in err and "pip install -e '.[png]'" in err


def test_outputs_are_checked_before_planning(capsys, tmp_path, monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("planned before checking the outputs")

    monkeypatch.setattr("clients.cli.plan.connect", never)
    monkeypatch.setattr("clients.cli.batch.connect", never)
    missing = tmp_path / "no-such-folder" / "route.svg"
    code, _, err = _run(
        capsys, "plan", "demo", "--start", "8,8", "--goal", "9,9", "--svg", str(missing)
    )
    assert (
        code == 3 and err == f"skyroute: {missing}: cannot write it (no folder {missing.parent})\n"
    )
    pairs = tmp_path / "pairs.json"
    pairs.write_text(json.dumps([{"start": [8, 8], "goal": [9, 9]}]))
    code, _, err = _run(capsys, "batch", "demo", str(pairs), "-o", str(missing))
    assert code == 3 and "no folder" in err


@pytest.mark.parametrize(
    ("argv", "doing"),
    [
        (["demo"], "skyroute demo"),
        (["serve"], "skyroute serve"),
        (["plan", "demo", "--start", "8,8", "--goal", "9,9"], "planning in this process"),
        (["replay", str(ROOT / "docs" / "crossing.json")], "planning in this process"),
    ],
)
def test_without_the_planner_the_commands_that_need_it_say_how_to_install_it(
    capsys, monkeypatch, argv, doing
):
    real_find_spec = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *rest: None if name in ("planner", "service") else real_find_spec(name, *rest),
    )
    code, out, err = _run(capsys, *argv)
    assert code == 6 and out == "" and err.startswith(f"skyroute: {doing}")
    assert "needs the full skyroute package" in err and "pip install skyroute" in err
