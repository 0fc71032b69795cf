from clients.cli.demo import main
from planner import DEMO_BOUNDS, DEMO_GOAL, DEMO_START, build_map, demo_city, plan


def test_demo_prints_a_row_per_algorithm(capsys):
    assert main([]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = {line.split()[0]: line.split() for line in lines[2:5]}
    assert set(rows) == {"astar", "apf", "astar_apf"}
    assert rows["astar_apf"][1] == "reached"
    # the hybrid is shorter and keeps more clearance than plain A* on the demo district
    assert float(rows["astar_apf"][2]) < float(rows["astar"][2])
    assert float(rows["astar_apf"][3]) > float(rows["astar"][3])
    # apf stops in a local minimum: no length of a flight to the goal, a note says how far
    assert rows["apf"][1:3] == ["local_minimum", "-"]
    city = build_map(demo_city(), bounds=DEMO_BOUNDS)
    short = plan(city, DEMO_START, DEMO_GOAL, algorithm="apf").metrics.length_m
    assert lines[5:] == [f"apf stopped short of the goal (local_minimum) after {short:.2f} m"]
