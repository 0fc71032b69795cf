"""bench.ab.overhead: the exported tree, and the per-pass table of interleaved samples."""

import subprocess
from pathlib import Path

from bench.ab import overhead as overhead_ab
from bench.ab.overhead import Sample


def test_export_tree_holds_the_revisions_files(tmp_path):
    tree = overhead_ab.export_tree("HEAD", tmp_path)
    listed = subprocess.run(
        ["git", "ls-tree", "--name-only", "HEAD", "service/"],
        cwd=Path(overhead_ab.__file__).resolve().parents[2],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    assert (tree / "service" / "main.py").is_file()
    assert sorted(p.relative_to(tree).as_posix() for p in (tree / "service").iterdir()) == listed
    assert not (tmp_path / "tree.tar").exists()


def test_summary_rows_pair_the_same_request_of_both_sides():
    old = [Sample(0, 0, 10.0, 8.0, []), Sample(0, 1, 6.0, 2.0, []), Sample(1, 0, 9.0, 8.0, [])]
    new = [Sample(0, 0, 11.0, 8.0, []), Sample(0, 1, 8.0, 2.0, []), None]  # pass 2 failed
    rows = overhead_ab.summary_rows({"old": old, "new": new})
    # pass 1 overheads: old 2 and 4, new 3 and 6 -> ratios 1.5 and 1.5; planner ratios 1
    assert rows == [
        ["1", "2", "3.00", "4.50", "1.500", "5.00", "5.00", "1.000"],
        ["all", "2", "3.00", "4.50", "1.500", "5.00", "5.00", "1.000"],
    ]
