"""The taut pass: slide vertices off cell centres to shorten a path, keeping each wall's floor.

:func:`planner.static.taut.tautening.tauten` is its entry point.
"""
