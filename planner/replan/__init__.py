"""The closed loop: fly a plan, observe, predict, replan; and live sessions of it.

:func:`planner.replan.loop.simulate` flies it; :mod:`planner.replan.session` is fed observations.
"""
