"""The work behind each route, run on worker threads: plan, stream, session, fleet, airspace.

Each flow converts the schema to the planner's problem (``convert``, ``tracks``) and back.
"""
