"""Two trees side by side: a git revision's exported files and the working tree, each run alone.

A script runs in a tree as ``python -P SCRIPT ...`` with the working directory and
``PYTHONPATH`` at that tree, so the packages it imports are that tree's (``-P``: not the
script's own folder). The exported tree is ``git archive`` of the revision
(:func:`bench.ab.overhead.export_tree`), removed afterwards.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

from bench.ab.overhead import export_tree

__all__ = ["WORKING_TREE", "check_inside", "revision_tree", "run_in"]

WORKING_TREE = Path(__file__).resolve().parents[2]


@contextmanager
def revision_tree(revision: str) -> Iterator[Path]:
    """The files of ``revision`` in a temporary folder, for as long as the block runs."""
    with tempfile.TemporaryDirectory(prefix="skyroute-ab-") as folder:
        yield export_tree(revision, Path(folder))


def run_in(tree: Path, arguments: Sequence[str], env: Mapping[str, str] | None = None) -> str:
    """Run ``python -P ARGUMENTS`` on ``tree``'s packages; its standard output.

    Its standard error passes through; a failure raises :class:`subprocess.CalledProcessError`.
    """
    environment = {**os.environ, **(env or {}), "PYTHONPATH": str(tree)}
    return subprocess.run(
        [sys.executable, "-P", *arguments],
        cwd=tree,
        env=environment,
        check=True,
        stdout=subprocess.PIPE,
        text=True,
    ).stdout


def check_inside(tree: Path, module_file: str) -> None:
    """Stop unless ``module_file`` (what the run imported) lies in ``tree``."""
    if not Path(module_file).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"the run on {tree} imported {module_file}, which is not in that tree")
