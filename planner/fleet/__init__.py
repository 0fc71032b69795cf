"""Fleets: UAV motions on one clock, their exact conflicts, prioritized planning.

:func:`planner.fleet.prioritized.plan_fleet` plans missions around the plans before them.
"""
