"""The app's runtime: settings, the runtime and its dependencies, bounded work, start and stop.

``service.main`` wires these into the FastAPI app; ``service.app.serve`` is ``skyroute serve``.
"""
