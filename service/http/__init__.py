"""HTTP in front of the app: the ASGI guard (key, admission), the body-size middleware, metrics.

Nothing here plans; it decides whether a request gets to.
"""
