"""The service's settings: limits, deadline, cache, API keys, state store (``SKYROUTE_*``).

One :class:`Settings` object, made of its groups: what bounds one request
(:mod:`service.app.settings_limits`), the service's capacity
(:mod:`service.app.settings_capacity`), the shared state and the airspace
(:mod:`service.app.settings_airspace`), and here who may call (API keys) and the demo map.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from service.app.api_keys import NamedKey, parse_keys
from service.app.settings_airspace import AirspaceSettings
from service.app.settings_capacity import WorkCapacity
from service.app.settings_limits import RequestLimits

__all__ = ["Settings"]


class Settings(BaseSettings, RequestLimits, WorkCapacity, AirspaceSettings):
    """Every tunable of the service; each field is read from ``SKYROUTE_<NAME>`` if set.

    Limits are enforced before any work starts. ``api_keys`` is comma-separated in the
    environment, each entry ``name:key`` (``SKYROUTE_API_KEYS=ops:k3y1,partner:k3y2``) or a
    bare key (``SKYROUTE_API_KEYS=key1,key2``, named ``key-1``, ``key-2`` by position); each
    name is a tenant that owns the airspace intents its key creates, and it is what logs and
    metrics show (:mod:`service.app.api_keys`). When empty, authentication is off and every
    request is the one tenant ``anonymous``. A settings error never shows the values given.

    >>> [k.name for k in Settings(api_keys="ops:a, b").api_keys]
    ['ops', 'key-2']
    >>> Settings(api_keys="ops:a, b").api_keys[1].key.get_secret_value()
    'b'
    >>> Settings().auth_enabled
    False
    """

    model_config = SettingsConfigDict(
        env_prefix="SKYROUTE_", frozen=True, extra="ignore", hide_input_in_errors=True
    )

    api_keys: Annotated[tuple[NamedKey, ...], NoDecode] = Field(
        (),
        description="Accepted API keys, each a named tenant ('name:key' or a bare key, named "
        "key-<position>); empty means no authentication.",
    )
    demo_map: bool = Field(True, description="Register the built-in demo district as 'demo'.")

    @field_validator("api_keys", mode="before")
    @classmethod
    def _named_keys(cls, value: object) -> object:
        if isinstance(value, str | list | tuple):
            return parse_keys(value)
        return value

    @property
    def auth_enabled(self) -> bool:
        """Whether ``/v1`` calls need an API key."""
        return bool(self.api_keys)
