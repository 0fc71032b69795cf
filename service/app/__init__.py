"""The app's runtime: settings, the runtime, bounded work, the guard, the map registry, start/stop.

``service.main`` wires these into the FastAPI app; ``service.app.serve`` is ``skyroute serve``.
Below it (the service's layers contract), ``service.http`` and ``service.maps`` know neither
the settings nor the runtime.
"""
