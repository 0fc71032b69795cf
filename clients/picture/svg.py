"""Write a :class:`~clients.picture.scene.Scene` as a standalone SVG document (text)."""

from __future__ import annotations

from xml.sax.saxutils import escape, quoteattr

from clients.picture.scene import BACKGROUND, Label, Line, Marker, Scene, Shape

__all__ = ["render_svg"]

_FONT = "DejaVu Sans, Helvetica, Arial, sans-serif"


def _n(value: float) -> str:
    return f"{value:.1f}".rstrip("0").rstrip(".")


def _shape(shape: Shape) -> str:
    path = " ".join(
        "M" + " L".join(f"{_n(x)},{_n(y)}" for x, y in ring) + " Z" for ring in shape.rings
    )
    opacity = f' fill-opacity="{shape.opacity}"' if shape.opacity < 1 else ""
    return (
        f'<path d="{path}" fill="{shape.fill}"{opacity} stroke="{shape.edge}" '
        'stroke-width="0.6" fill-rule="evenodd"/>'
    )


def _line(line: Line) -> str:
    points = " ".join(f"{_n(x)},{_n(y)}" for x, y in line.points)
    dash = f' stroke-dasharray="{_n(line.dash[0])} {_n(line.dash[1])}"' if line.dash else ""
    return (
        f'<polyline points="{points}" fill="none" stroke="{line.colour}" '
        f'stroke-width="{_n(line.width_px)}" stroke-linejoin="round" stroke-linecap="round"{dash}/>'
    )


def _marker(marker: Marker) -> str:
    x, y = (_n(v) for v in marker.centre)
    ring = (
        f'<circle cx="{x}" cy="{y}" r="{_n(marker.ring_px)}" fill="none" '
        f'stroke="{marker.colour}" stroke-width="2"/>'
        if marker.ring_px
        else ""
    )
    return (
        f'{ring}<circle cx="{x}" cy="{y}" r="{_n(marker.radius_px)}" fill="{marker.colour}" '
        'stroke="#ffffff" stroke-width="1.5"/>'
    )


def _label(label: Label) -> str:
    weight = ' font-weight="bold"' if label.bold else ""
    return (
        f'<text x="{_n(label.at[0])}" y="{_n(label.at[1])}" font-size="{_n(label.size_px)}" '
        f'fill="{label.colour}"{weight}>{escape(label.text)}</text>'
    )


def render_svg(scene: Scene, title: str = "skyroute plan") -> str:
    """The scene as SVG 1.1 text (no external references)."""
    x, y, w, h = scene.map_area
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{scene.width_px}" '
        f'height="{scene.height_px}" viewBox="0 0 {scene.width_px} {scene.height_px}" '
        f"font-family={quoteattr(_FONT)}>",
        f"<title>{escape(title)}</title>",
        '<rect width="100%" height="100%" fill="#ffffff"/>',
        f'<rect x="{_n(x)}" y="{_n(y)}" width="{_n(w)}" height="{_n(h)}" fill="{BACKGROUND}" '
        'stroke="#dadce0"/>',
        '<g id="obstacles">',
        *(_shape(s) for s in scene.shapes),
        '</g><g id="paths">',
        *(_line(line) for line in scene.lines),
        *(_marker(m) for m in scene.markers),
        '</g><g id="legend">',
        *(
            f'<rect x="{_n(px)}" y="{_n(py)}" width="{_n(pw)}" height="{_n(ph)}" rx="4" '
            'fill="#ffffff" fill-opacity="0.92" stroke="#dadce0"/>'
            for px, py, pw, ph in scene.panels
        ),
        *(_line(line) for line in scene.overlay_lines),
        *(_marker(m) for m in scene.overlay_markers),
        *(_label(label) for label in scene.labels),
        "</g></svg>",
    ]
    return "\n".join(parts) + "\n"
