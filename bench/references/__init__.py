"""Exact references the planners are measured against: visibility-graph shortest paths, free space.

Shapely and numpy only; independent of the planner's own code.
"""
