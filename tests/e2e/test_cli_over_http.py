"""``skyroute plan --url`` against uvicorn on 127.0.0.1."""

from __future__ import annotations

from clients.cli.main import main


def test_plan_against_a_server_with_url(server, capsys):
    code = main(["plan", "demo", "--start", "8,8", "--goal", "392,388", "--url", server])
    out = capsys.readouterr().out
    assert code == 0 and out.splitlines()[1].split()[:2] == ["astar_apf", "reached"]
