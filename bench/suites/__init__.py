"""The suites ``python -m bench.run`` runs side by side: each measures and returns plain results.

Nothing here writes Markdown; :mod:`bench.reports` renders them.
"""
