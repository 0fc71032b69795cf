"""API keys as named tenants: ``SKYROUTE_API_KEYS=name:key,...``, unnamed keys still work.

A name is what logs and metrics show; an unnamed key gets one from its position (``key-2``),
never from the key. Errors in the setting never echo a key.
"""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from service.app.api_keys import ANONYMOUS, tenant_of
from service.app.settings import Settings
from service.problems.errors import UnauthorizedError


def _names_and_keys(settings: Settings) -> list[tuple[str, str]]:
    return [(k.name, k.key.get_secret_value()) for k in settings.api_keys]


def test_named_and_unnamed_keys():
    assert _names_and_keys(Settings(api_keys="alice:k-a, bob : k-b ,k-c")) == [
        ("alice", "k-a"),
        ("bob", "k-b"),
        ("key-3", "k-c"),
    ]
    assert _names_and_keys(Settings(api_keys="key1,key2")) == [("key-1", "key1"), ("key-2", "key2")]
    assert _names_and_keys(Settings(api_keys="ops:with:colons")) == [("ops", "with:colons")]
    assert Settings(api_keys="").api_keys == () and not Settings(api_keys=" , ").auth_enabled


def test_the_environment_form(monkeypatch):
    monkeypatch.setenv("SKYROUTE_API_KEYS", "alice:k-a,k-b")
    assert _names_and_keys(Settings()) == [("alice", "k-a"), ("key-2", "k-b")]


@pytest.mark.parametrize(
    "value",
    [
        "alice:s3cret-one,alice:s3cret-two",  # one name twice
        "alice:s3cret-one,bob:s3cret-one",  # one key twice
        "key-2:s3cret-one,s3cret-two",  # a given name that an unnamed key would get
        "al ice:s3cret-one",  # not a name
        "alice:",  # no key
        "s3cret-one,s3cret-one",
    ],
)
def test_bad_key_lists_are_refused_without_echoing_a_key(value):
    with pytest.raises(ValidationError) as refused:
        Settings(api_keys=value)
    assert "s3cret" not in str(refused.value)
    assert "api_keys" in str(refused.value)


def test_a_key_is_its_tenant():
    keys = Settings(api_keys="alice:k-a,k-b").api_keys
    assert tenant_of(keys, "k-a") == "alice" and tenant_of(keys, "k-b") == "key-2"
    assert tenant_of((), None) == ANONYMOUS == tenant_of((), "anything")
    for wrong in (None, "", "k-", "alice", "key-2"):
        with pytest.raises(UnauthorizedError):
            tenant_of(keys, wrong)
