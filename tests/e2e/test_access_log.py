"""Issue 22, defect 9: no API key ever reaches the log of a real uvicorn.

uvicorn writes each request's path with its query into the access log, and each WebSocket
handshake's into its error log (``"WebSocket /v1/replan/ws?api_key=..." [accepted]``); at
debug level the websockets library adds every handshake header. The server here logs at debug
level into a file, which the test reads once the server has stopped.
"""

from __future__ import annotations

import httpx
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

KEY, WRONG = "s3cret-key-9f", "wr0ng-key-7c"


def _open_and_close(url, **options):
    try:
        with connect(url, open_timeout=30, **options) as session:
            session.close()
    except ConnectionClosed:
        pass


def test_api_keys_never_reach_the_log(start_uvicorn_process, tmp_path):
    log_path = tmp_path / "uvicorn.log"
    env = {"SKYROUTE_API_KEYS": f"ops:{KEY}"}
    with start_uvicorn_process(env, log=("debug", log_path)) as (base, _):
        ws = base.replace("http://", "ws://") + "/v1/replan/ws"
        _open_and_close(f"{ws}?api_key={KEY}")
        _open_and_close(f"{ws}?other=1&api%5Fkey={KEY}")  # a percent-encoded name is the same
        _open_and_close(f"{ws}?api_key={WRONG}")
        _open_and_close(ws, subprotocols=["skyroute.v1", f"key.{KEY}"])
        _open_and_close(ws, additional_headers={"X-API-Key": KEY})
        listed = httpx.get(f"{base}/v1/airspace/demo/intents?api_key={KEY}", timeout=30)
        assert listed.status_code == 401  # the HTTP routes take no key from the query
        bearer = {"Authorization": f"Bearer {KEY}"}
        assert httpx.get(f"{base}/v1/maps/demo", headers=bearer, timeout=60).status_code == 200
    logged = log_path.read_text()
    assert '"WebSocket /v1/replan/ws?api_key=***" [accepted]' in logged
    assert '"WebSocket /v1/replan/ws?other=1&api%5Fkey=***" [accepted]' in logged
    assert '"GET /v1/airspace/demo/intents?api_key=*** HTTP/1.1" 401' in logged
    assert '"GET /v1/maps/demo HTTP/1.1" 200' in logged  # the access log is on
    assert "< sec-websocket-protocol: skyroute.v1, key.***" in logged  # debug: the headers
    assert "< x-api-key: ***" in logged
    assert KEY not in logged and WRONG not in logged
