"""Seeded inputs: start-goal pairs on the Hamburg maps, moving-obstacle scenarios over a plan.

The same seed gives the same pairs on every revision.
"""
