"""The errors of an operational intent's versions, states and volumes (issue 20).

::

    ServiceError                     (:mod:`service.problems.errors`)
    ├── StaleOvnError                the OVN given is not the intent's current one
    ├── InvalidStateTransitionError  F3548 does not go from the intent's state to that one
    ├── InvalidVolumeError           a 4D volume F3548 or the map cannot take
    └── AirspaceNotClearError        no plan's volumes clear the airspace within the limits

Which status and code each answers with is :data:`service.problems.table.KINDS`, the one table.
"""

from __future__ import annotations

from service.problems.errors import ServiceError

__all__ = [
    "AirspaceNotClearError",
    "InvalidStateTransitionError",
    "InvalidVolumeError",
    "StaleOvnError",
]


class StaleOvnError(ServiceError):
    """The OVN given is not the intent's current one: it changed since the caller read it.

    ``current_version`` is the intent's version now; the caller reads it again (``GET``) for
    its OVN.
    """

    def __init__(self, message: str, *, current_version: int, field: str = "ovn") -> None:
        super().__init__(message, field=field)
        self.current_version = current_version


class InvalidStateTransitionError(ServiceError):
    """F3548 does not let an intent go from its state to the one asked for."""


class InvalidVolumeError(ServiceError):
    """A 4D volume that cannot be kept: times or altitudes out of order, a polygon not simple."""


class AirspaceNotClearError(ServiceError):
    """No plan of the mission has volumes that clear the airspace within the attempts and delay.

    (:mod:`service.flows.clearing`: every plan tried met an accepted intent that outranks it.)
    """
