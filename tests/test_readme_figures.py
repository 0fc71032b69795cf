"""Every example answer in README.md, and docs/plan.svg, is what the code answers now.

The marked blocks are made afresh by the command that writes them (``python
docs/readme_figures.py --write``) and compared with what README.md shows: JSON to 1e-6, text
exactly, timings and the departure clock aside.
"""

from __future__ import annotations

import doctest
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

from docs import figure_checks, figure_text
from docs import readme_figures as figures
from docs.figure_checks import differences, json_differences, without_volatile

ROOT = Path(__file__).resolve().parents[1]
TEXT = (ROOT / "README.md").read_text()
REGIONS = {region.name: region for region in figures.regions(TEXT)}
FIX = "run: python docs/readme_figures.py --write"


@pytest.fixture(scope="module")
def made() -> Iterator[dict[str, figures.Made]]:
    with figures.Runner() as runner:
        yield figures.make(TEXT, runner)


def test_every_example_answer_of_the_readme_is_marked():
    assert list(REGIONS) == ["fleet", "plan", "problem", "district", "picture", "replay", "stream"]
    assert set(REGIONS) == set(figures.MAKERS)
    opened, closed = (re.findall(rf"(?m)^<!-- {mark}", TEXT) for mark in ("figures: ", "/figures"))
    assert len(opened) == len(closed) == len(REGIONS)
    # a command shown with what it prints or answers is in a marked block
    answered = re.finditer(r"```bash\n(?:curl|skyroute) [^`]*```\n\n```(?:json|text)\n", TEXT)
    spans = [(r.start, r.end) for r in REGIONS.values()]
    for found in answered:
        assert any(start <= found.end() <= end for start, end in spans), found[0]


@pytest.mark.parametrize("name", list(REGIONS))
def test_each_marked_block_shows_what_the_code_answers(made, name):
    assert differences(REGIONS[name].shown, made[name].markdown) == [], FIX
    for path, content in made[name].files.items():
        assert (ROOT / path).read_text() == content, f"{path} differs; {FIX}"


def test_a_drifted_figure_is_caught_and_a_timing_is_not():
    shown = {"metrics": {"length_m": 549.1899083656565, "planning_ms": 17.8}, "reached": True}
    assert (
        json_differences(shown, {**shown, "metrics": {"length_m": 549.1899088, "planning_ms": 1.0}})
        == []
    )
    assert json_differences(
        shown, {**shown, "metrics": {"length_m": 549.19, "planning_ms": 17.8}}
    ) == ["metrics.length_m: 549.1899083656565 shown, 549.19 now"]
    assert json_differences(shown, {**shown, "reached": False}) == [
        "reached: True shown, False now"
    ]
    assert json_differences(shown, {"reached": True}) != []  # a member gone
    row = "astar        reached           390.81         1.85          6.41         27     97.70"
    assert without_volatile(f"{row}     2.81") == without_volatile(f"{row}    10.18")
    assert without_volatile(f"{row}     2.81") != without_volatile(f"{row[:-1]}1     2.81")
    replan = "-> apf_detour (196 ms), 426.7 m to go"
    assert without_volatile(replan) == without_volatile(replan.replace("196", "3"))
    assert without_volatile(replan) != without_volatile(replan.replace("426.7", "426.8"))


@pytest.mark.parametrize("module", [figure_checks, figure_text], ids=lambda m: m.__name__)
def test_the_examples_of_the_figure_modules(module):
    # docs/ is not in pytest's testpaths: its modules' examples run here
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
