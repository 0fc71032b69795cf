"""The Redis store sends its scripts by SHA1 (EVALSHA), and whole only when the server lost them.

The oracle is redis-server's own count of the commands it ran (``INFO commandstats``), on a
server of this test's own, so no other test's commands are counted.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import redis

from bench.common.redis_server import redis_available, start_redis
from service.store import IntentExtent, IntentRecord, RedisStore

NOW_S = 1_000.0


@pytest.fixture
def own_redis() -> Iterator[str]:
    missing = redis_available()
    if missing is not None:
        pytest.skip(missing)
    with start_redis() as url:
        yield url


def _record(k: int) -> IntentRecord:
    """Intents apart from each other (none meets another): each accepted."""
    x = 200.0 * k
    return IntentRecord(f"i{k}", NOW_S + 600.0, b"{}", IntentExtent(x, 0, x + 100, 100, NOW_S))


def _calls(server: redis.Redis, command: str) -> int:
    stats = server.info("commandstats").get(f"cmdstat_{command}", {})
    return int(stats.get("calls", 0)) - int(stats.get("failed_calls", 0))


def test_an_accept_sends_its_scripts_by_sha_and_again_whole_after_a_flush(own_redis: str) -> None:
    server = redis.Redis.from_url(own_redis)
    store = RedisStore(own_redis)
    try:
        for k in range(3):  # the first of each script is sent whole: the server has none yet
            assert store.accept_intent("m", _record(k), lambda near: None, NOW_S) is None
        server.config_resetstat()
        for k in range(3, 6):
            assert store.accept_intent("m", _record(k), lambda near: None, NOW_S) is None
        assert _calls(server, "eval") == 0
        assert _calls(server, "evalsha") == 6  # each accept: its snapshot's read, its commit
        server.script_flush()  # a restarted server, say: the scripts are gone
        server.config_resetstat()
        for k in range(6, 9):
            assert store.accept_intent("m", _record(k), lambda near: None, NOW_S) is None
        assert _calls(server, "eval") == 2  # the read's and the commit's, once each
        assert _calls(server, "evalsha") == 4
        stored = store.active_intents("m", NOW_S)
        assert sorted(r.intent_id for r in stored) == [f"i{k}" for k in range(9)]
    finally:
        store.close()
        server.close()
