"""The service's own log lines follow uvicorn's ``--log-level``."""

from __future__ import annotations

import logging

import pytest
import uvicorn.config

from service.app.lifecycle import _log_beside_uvicorn

_NAMES = ("skyroute", "uvicorn", "uvicorn.error", "uvicorn.access")


@pytest.fixture
def loggers_restored():
    """Put back the loggers that uvicorn's config and the service touch."""
    kept = [logging.getLogger(name) for name in _NAMES]
    saved = [(log, log.level, list(log.handlers), log.propagate) for log in kept]
    yield
    for log, level, handlers, propagate in saved:
        log.setLevel(level)
        log.handlers[:] = handlers
        log.propagate = propagate


@pytest.mark.parametrize(("asked", "level"), [("warning", logging.WARNING), ("info", logging.INFO)])
def test_the_service_logs_at_the_level_uvicorn_was_given(loggers_restored, asked, level):
    uvicorn.config.Config("service.main:app", log_level=asked)  # sets up logging as uvicorn does
    ours = logging.getLogger("skyroute")
    ours.handlers.clear()
    ours.propagate = False  # as under uvicorn, where no handler is above it (pytest's root has)
    ours.setLevel(logging.NOTSET)
    _log_beside_uvicorn()
    assert ours.handlers == logging.getLogger("uvicorn").handlers
    assert logging.getLogger("skyroute.service").getEffectiveLevel() == level
