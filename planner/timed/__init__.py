"""Planning around moving obstacles: safe intervals, SIPP, timed smoothing, reactive APF.

:mod:`planner.timed.pipeline` is the time-aware pipeline.
"""
