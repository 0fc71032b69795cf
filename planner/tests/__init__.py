"""The planner's own unit tests, one folder a layer: they test the layers from inside.

Everything outside ``planner/`` (service, clients, bench, tests/) imports only the facade.
"""
