"""Maps: building one within the limits it is given, and the byte-sized cache of built maps.

Registration (canonical JSON, content id, the state store, the settings' limits as a
:class:`~service.maps.limits.BuildLimits`) is :mod:`service.app.registry`; built maps are this
process's cache.
"""
