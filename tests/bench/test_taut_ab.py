import importlib

import numpy as np
import shapely

from bench.ab.taut import main, tauten_at
from planner import Bounds
from planner.geometry.edges import EdgeIndex
from planner.static.taut.tautening import tauten


def test_a_revisions_taut_pass_loads_beside_the_working_trees(tmp_path):
    old = tauten_at("HEAD", tmp_path)
    assert old.__module__ == "taut_old.tautening"  # not the working tree's module
    walls = importlib.import_module("taut_old.walls")
    assert hasattr(walls, "OldWalls") and not hasattr(walls, "Walls")  # no name numba confuses
    index = EdgeIndex.over([shapely.box(4, 0, 6, 4)], Bounds(0, 0, 10, 10))
    bent = np.array([[0.5, 2.0], [5.0, 6.5], [9.5, 2.0]])
    theirs, ours = old(index, bent, np.array([1.0, 1.0])), tauten(index, bent, np.array([1.0, 1.0]))
    assert ours.saved_m > 0.5
    assert theirs.saved_m > 0.5 and np.isclose(theirs.saved_m, ours.saved_m, atol=0.2)


def test_the_ab_table_times_both_taut_passes_on_a_real_map(bench_data, capsys):
    main(["HEAD", "hamburg_jungfernstieg", "--pairs", "1", "--no-gaps"])
    rows = [line.split("|")[1:-1] for line in capsys.readouterr().out.splitlines()[2:]]
    assert len(rows) == 4  # two samplings x two planners
    for row in rows:
        length, _, taut_old, taut_new, taut_ratio = (float(cell) for cell in row[6:11])
        assert length == 1.0  # the working tree against itself: the same paths
        assert taut_old > 0 and taut_new > 0 and taut_ratio > 0
