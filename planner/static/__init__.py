"""Planning among static obstacles: APF, detours, smoothing, the taut pass, the pipelines.

``astar_apf`` is :mod:`planner.static.hybrid`; the taut pass is :mod:`planner.static.taut`.
"""
