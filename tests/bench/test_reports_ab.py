"""bench.ab.reports: two reports' tables compared cell by cell, timings apart."""

from bench.ab.reports import compare, main

BEFORE = """# report

## Hamburg

| planner | reached | length m | call ms | clearance check m |
|---|---:|---:|---:|---:|
| astar | 50/50 | 812.4 | 2.8 | 8.9e-16 |
| astar_apf | 50/50 | 790.1 | 6.6 | 5.3e-15 |

## Speed against pyastar2d

| map | ours / peer |
|---|---:|
| Berlin | 0.238 |
"""


def test_a_changed_length_is_a_figure_and_a_changed_time_is_not():
    after = BEFORE.replace("790.1", "791.0").replace("6.6", "3.8").replace("0.238", "0.248")
    result = compare(BEFORE, after)
    assert [(old.text, new.text) for old, new in result.figures] == [("790.1", "791.0")]
    assert sorted(new.text for _, new in result.timings) == ["0.248", "3.8"]
    # 2 rows x 4 cells + 1: 3 changed, the residuals (below 1e-9) count as equal
    assert result.same == 6 and result.unpaired == 0


def test_residuals_at_machine_precision_are_equal_and_a_missing_row_is_unpaired():
    after = BEFORE.replace("8.9e-16", "1.8e-15").replace(
        "| astar_apf | 50/50 | 790.1 | 6.6 | 5.3e-15 |\n", ""
    )
    result = compare(BEFORE, after)
    assert result.figures == [] and result.timings == []
    assert result.same == 5 and result.unpaired == 4


def test_the_command_fails_only_when_a_figure_differs(tmp_path, capsys):
    before, after = tmp_path / "before.md", tmp_path / "after.md"
    before.write_text(BEFORE)
    after.write_text(BEFORE.replace("2.8", "1.5"))
    assert main([str(before), str(after)]) == 0
    after.write_text(BEFORE.replace("50/50 | 812.4", "49/50 | 812.4"))
    assert main([str(before), str(after)]) == 1
    assert "reached: 50/50 -> 49/50" in capsys.readouterr().out
