"""One planning problem: the reusable map, the problem object, endpoint checks, the grid route.

Built on the layers below; every planner above takes a PlanningProblem.
"""
