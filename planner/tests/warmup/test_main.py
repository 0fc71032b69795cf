"""``python -m planner.warmup``: compiles the named groups and reports each on its descriptor."""

from __future__ import annotations

import os

import pytest

from planner.warmup.__main__ import main


def test_each_group_is_reported_as_a_line_of_name_seconds_and_cpu_seconds():
    read_fd, write_fd = os.pipe()
    try:
        assert main(["--report-fd", str(write_fd), "apf", "static"]) == 0
        os.close(write_fd)
        lines = os.read(read_fd, 4096).decode().splitlines()
    finally:
        os.close(read_fd)
    assert [line.split()[0] for line in lines] == ["apf", "static"]
    assert all(float(field) >= 0 for line in lines for field in line.split()[1:])


def test_an_unknown_group_is_refused():
    with pytest.raises(SystemExit):
        main(["nope"])
