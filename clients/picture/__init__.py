"""Pictures of plans: the map, the path, the baselines and the smallest clearance, as SVG or PNG."""

from clients.picture.geometry import MapShapes, closest_approach, shapes_from_document
from clients.picture.scene import Scene, plan_scene
from clients.picture.svg import render_svg

__all__ = [
    "MapShapes",
    "Scene",
    "closest_approach",
    "plan_scene",
    "render_svg",
    "shapes_from_document",
]
