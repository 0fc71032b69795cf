"""The README's example answers and docs/plan.svg, made by running the README's own commands.

::

    python docs/readme_figures.py --write   # rewrite the marked blocks of README.md, docs/plan.svg
    python docs/readme_figures.py           # list what differs from what the code answers now

A marked block of README.md is ``<!-- figures: NAME -->`` ... ``<!-- /figures -->``: a
```` ```bash ```` block with the command as a reader types it (a ``curl`` line, or a ``skyroute``
command run in a copy of ``docs/``), then what running it gives, made by :data:`MAKERS` from
the answer. ``curl`` lines go to the app in this process (``service.main.create_app``, the demo
map registered, a state folder of its own), whatever host they name. Volatile values (timings,
the departure clock) are shown but never compared (:mod:`docs.figure_checks`).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import shlex
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script: the project's packages and docs/ importable
    sys.path.insert(0, str(ROOT))

from docs.figure_checks import differences  # noqa: E402
from docs.figure_text import fleet_answer, json_block, stream_story, stream_text  # noqa: E402

__all__ = ["MAKERS", "Made", "Region", "Runner", "main", "make", "regions", "rewrite"]

README = ROOT / "README.md"
_SHOWN = 5  # differences listed per block
_REGION = re.compile(
    r"<!-- figures: (?P<name>[\w-]+) -->\n```bash\n(?P<command>.*?)```\n(?P<shown>.*?)"
    r"<!-- /figures -->",
    flags=re.S,
)


@dataclass(frozen=True)
class Region:
    """A marked block: its name, the command it shows, and what follows it (``shown``)."""

    name: str
    command: str
    shown: str
    start: int  # where ``shown`` starts and ends in the README's text
    end: int


@dataclass(frozen=True)
class Made:
    """What running a region's command gives: its Markdown, and files (path under the root)."""

    markdown: str
    files: dict[str, str]


def regions(text: str) -> list[Region]:
    """The marked blocks of a README's ``text``, in order."""
    return [
        Region(
            name=m["name"],
            command=m["command"].replace("\\\n", " "),
            shown=m["shown"],
            start=m.start("shown"),
            end=m.end("shown"),
        )
        for m in _REGION.finditer(text)
    ]


class Runner(contextlib.AbstractContextManager["Runner"]):
    """The app in this process for ``curl`` lines, and the ``skyroute`` command for the rest.

    Both use a state folder of their own (no API key), removed at the end, so that nothing
    depends on, or is left in, the machine's state.
    """

    def __init__(self) -> None:
        self._stack = contextlib.ExitStack()
        self.folder = Path()

    def __enter__(self) -> Runner:
        from clients.cli.inprocess import INPROCESS_URL, InProcessService

        self.folder = Path(self._stack.enter_context(tempfile.TemporaryDirectory()))
        self._stack.enter_context(
            _environment(SKYROUTE_STATE_DIR=str(self.folder / "state"), SKYROUTE_API_KEYS="")
        )
        service = self._stack.enter_context(InProcessService())
        service.wait_ready(timeout_s=600.0)
        self._http = self._stack.enter_context(
            httpx.Client(transport=service.transport, base_url=INPROCESS_URL, timeout=600.0)
        )
        shutil.copytree(ROOT / "docs", self.folder / "docs", ignore=shutil.ignore_patterns("*.py"))
        return self

    def __exit__(self, *exc: object) -> None:
        self._stack.close()

    def curl(self, command: str) -> tuple[dict[str, Any], str]:
        """The body a ``curl ... -d '{json}'`` line sends, and the text the app answers."""
        argv = shlex.split(command)
        assert argv[0] == "curl", command
        url = next(arg for arg in argv[1:] if "localhost:" in arg)
        body = json.loads(argv[argv.index("-d") + 1])
        path = "/" + url.split("/", 1)[1]
        return body, self._http.post(path, json=body).text

    def skyroute(self, command: str) -> str:
        """What a ``skyroute`` command prints, run in the runner's copy of ``docs/``."""
        from clients.cli.main import main as skyroute

        argv = shlex.split(command)
        assert argv[0] == "skyroute", command
        printed = io.StringIO()
        with _working_folder(self.folder), contextlib.redirect_stdout(printed):
            code = skyroute(argv[1:])
        assert code == 0, f"{command}: exit code {code}"
        return printed.getvalue()


@contextlib.contextmanager
def _environment(**values: str) -> Iterator[None]:
    before = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


@contextlib.contextmanager
def _working_folder(folder: Path) -> Iterator[None]:
    before = Path.cwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(before)


def _answer(runner: Runner, region: Region) -> Made:
    return Made(json_block(json.loads(runner.curl(region.command)[1])), {})


def _fleet(runner: Runner, region: Region) -> Made:
    return Made(json_block(fleet_answer(json.loads(runner.curl(region.command)[1]))), {})


def _stream(runner: Runner, region: Region) -> Made:
    body, text = runner.curl(region.command)
    return Made(f"\n{stream_story(body, text)}\n\n```text\n{stream_text(text)}\n```\n", {})


def _printed(runner: Runner, region: Region) -> Made:
    return Made(f"\n```text\n{runner.skyroute(region.command)}```\n", {})


def _picture(runner: Runner, region: Region) -> Made:
    runner.skyroute(region.command)
    name = "docs/plan.svg"
    assert name in region.command, region.command
    return Made("", {name: (runner.folder / name).read_text()})


MAKERS: dict[str, Callable[[Runner, Region], Made]] = {
    "plan": _answer,
    "problem": _answer,
    "fleet": _fleet,
    "stream": _stream,
    "district": _printed,
    "picture": _picture,
    "replay": _printed,
}


def make(text: str, runner: Runner) -> dict[str, Made]:
    """Every marked block of ``text`` made afresh, by name."""
    return {region.name: MAKERS[region.name](runner, region) for region in regions(text)}


def rewrite(text: str, made: dict[str, Made]) -> str:
    """``text`` with each marked block that differs from what was made replaced by it.

    A block that differs only in its timings is left as it is, so that writing twice changes
    nothing.
    """
    for region in reversed(regions(text)):
        if differences(region.shown, made[region.name].markdown):
            text = text[: region.start] + made[region.name].markdown + text[region.end :]
    return text


def main(argv: list[str] | None = None) -> int:
    """Check (exit 1 on a difference) or, with ``--write``, rewrite the README's figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite README.md and docs/")
    args = parser.parse_args(argv)
    text = README.read_text()
    with Runner() as runner:
        made = make(text, runner)
    files = {name: content for m in made.values() for name, content in m.files.items()}
    stale = [name for name, content in files.items() if (ROOT / name).read_text() != content]
    if args.write:
        README.write_text(rewrite(text, made))
        for name in stale:
            (ROOT / name).write_text(files[name])
        return 0
    found = [
        f"{region.name}: {line}"
        for region in regions(text)
        for line in differences(region.shown, made[region.name].markdown)[:_SHOWN]
    ]
    found += [f"{name} differs" for name in stale]
    print("\n".join(found) or "README.md and docs/ are what the code answers")
    return 1 if found else 0


if __name__ == "__main__":
    raise SystemExit(main())
