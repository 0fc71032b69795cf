"""The app's runtime: settings, the runtime, bounded work, the guard, the map registry, start/stop.

The map registry's maps are kept per tenant in the state store, and expire when idle
(:mod:`service.app.map_uses`).

``service.main`` wires these into the FastAPI app; ``service.app.serve`` is ``skyroute serve``.
Below it (the service's layers contract), ``service.http`` and ``service.maps`` know neither
the settings nor the runtime.
"""
