"""Errors as problem+json: the service's own errors, the code table, the handlers, caller's terms.

Every planner error becomes HTTP in :mod:`service.problems.table` and nowhere else.
"""
