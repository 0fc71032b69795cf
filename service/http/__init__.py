"""HTTP pieces the app's ASGI stack is built of: the body read before admission, limits, metrics.

The guard that uses them to admit a request is :mod:`service.app.guard`. Nothing here plans,
and nothing here knows the settings or the runtime: the bounds on bodies arrive as one
:class:`~service.http.bodies.BodyLimits`.
"""
