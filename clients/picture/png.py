"""Draw a :class:`~clients.picture.scene.Scene` as PNG with Pillow (the ``png`` extra).

Drawn at twice the size and scaled down, so that edges are smooth.
"""

from __future__ import annotations

import math
from pathlib import Path

from clients.picture.geometry import XY
from clients.picture.scene import BACKGROUND, Line, Marker, Scene

__all__ = ["PNG_NEEDS", "write_png"]

PNG_NEEDS = (
    "PNG pictures need Pillow, which is not installed: pip install 'skyroute[png]' "
    "(in a checkout of skyroute: pip install -e '.[png]'; beside the client alone: "
    "pip install pillow)"
)
_SUPERSAMPLE = 2


def _rgba(colour: str, opacity: float = 1.0) -> tuple[int, int, int, int]:
    value = colour.lstrip("#")
    r, g, b = (int(value[i : i + 2], 16) for i in (0, 2, 4))
    return r, g, b, round(255 * opacity)


def _dashes(points: tuple[XY, ...], on: float, off: float) -> list[tuple[XY, XY]]:
    """The drawn pieces of a dashed polyline; the pattern runs on across its corners."""
    pieces = []
    phase = 0.0  # distance into the current on+off period
    for (x0, y0), (x1, y1) in zip(points[:-1], points[1:], strict=True):
        length = math.hypot(x1 - x0, y1 - y0)
        position = 0.0
        while position < length:
            step = min((on if phase < on else on + off) - phase, length - position)
            if phase < on and length > 0:
                a, b = position / length, (position + step) / length
                pieces.append(
                    (
                        (x0 + a * (x1 - x0), y0 + a * (y1 - y0)),
                        (x0 + b * (x1 - x0), y0 + b * (y1 - y0)),
                    )
                )
            position += step
            phase = (phase + step) % (on + off)
    return pieces


def write_png(scene: Scene, path: str | Path) -> Path:
    """Write ``scene`` to ``path`` as PNG; ImportError (with :data:`PNG_NEEDS`) without Pillow."""
    try:
        from PIL import Image, ImageDraw, ImageFont
    except ImportError as error:
        raise ImportError(PNG_NEEDS) from error
    k = _SUPERSAMPLE
    image = Image.new("RGB", (scene.width_px * k, scene.height_px * k), "#ffffff")
    draw = ImageDraw.Draw(image, "RGBA")

    def sc(points: tuple[XY, ...]) -> list[XY]:
        return [(x * k, y * k) for x, y in points]

    def line(item: Line) -> None:
        if item.dash:
            for a, b in _dashes(item.points, item.dash[0], item.dash[1]):
                draw.line(sc((a, b)), fill=_rgba(item.colour), width=round(item.width_px * k))
        else:
            draw.line(
                sc(item.points),
                fill=_rgba(item.colour),
                width=round(item.width_px * k),
                joint="curve",
            )

    def dots(markers: tuple[Marker, ...]) -> None:
        for m in markers:
            x, y = m.centre[0] * k, m.centre[1] * k
            if m.ring_px:
                r = m.ring_px * k
                draw.ellipse((x - r, y - r, x + r, y + r), outline=_rgba(m.colour), width=2 * k)
            r = m.radius_px * k
            draw.ellipse(
                (x - r, y - r, x + r, y + r),
                fill=_rgba(m.colour),
                outline=(255, 255, 255, 255),
                width=k + 1,
            )

    x, y, w, h = scene.map_area
    draw.rectangle(
        (x * k, y * k, (x + w) * k, (y + h) * k), fill=_rgba(BACKGROUND), outline=_rgba("#dadce0")
    )
    for shape in scene.shapes:
        exterior, *holes = shape.rings
        draw.polygon(sc(exterior), fill=_rgba(shape.fill, shape.opacity), outline=_rgba(shape.edge))
        for hole in holes:
            draw.polygon(sc(hole), fill=_rgba(BACKGROUND), outline=_rgba(shape.edge))
    for item in scene.lines:
        line(item)
    dots(scene.markers)
    for px, py, pw, ph in scene.panels:
        draw.rounded_rectangle(
            (px * k, py * k, (px + pw) * k, (py + ph) * k),
            radius=4 * k,
            fill=(255, 255, 255, 235),
            outline=_rgba("#dadce0"),
        )
    for item in scene.overlay_lines:
        line(item)
    dots(scene.overlay_markers)
    for label in scene.labels:
        font = ImageFont.load_default(size=label.size_px * k)
        draw.text(
            (label.at[0] * k, label.at[1] * k),
            label.text,
            fill=_rgba(label.colour),
            font=font,
            anchor="ls",
            stroke_width=1 if label.bold else 0,
            stroke_fill=_rgba(label.colour),
        )
    small = image.resize((scene.width_px, scene.height_px), Image.Resampling.LANCZOS)
    target = Path(path)
    small.convert("RGB").save(target, "PNG", optimize=True)
    return target
