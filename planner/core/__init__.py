"""The planner's floor: value types, tuning and vehicle settings, typed errors, the deadline.

Every other layer may import it; it imports nothing of the planner.
"""
