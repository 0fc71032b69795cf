"""The static world: polygons, grid and rasterisation, exact edge distances, fields, metrics.

Built on core only; nothing here knows about search or time.
"""
