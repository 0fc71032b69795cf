from clients.cli.demo import main


def test_demo_prints_a_row_per_algorithm(capsys):
    assert main([]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = {line.split()[0]: line.split() for line in lines[2:]}
    assert set(rows) == {"astar", "apf", "astar_apf"}
    assert rows["astar_apf"][1] == "reached"
    # the hybrid is shorter and keeps more clearance than plain A* on the demo district
    assert float(rows["astar_apf"][2]) < float(rows["astar"][2])
    assert float(rows["astar_apf"][3]) > float(rows["astar"][3])
