"""Output formats: GeoJSON, QGroundControl .plan and QGC WPL 110 missions, and the answer in each.

Pure functions of a planned path; the routes pick one by ``format``.
"""
