"""GET /: the web viewer, one page of plain HTML, CSS and JavaScript, with Leaflet beside it.

The page's files live in ``service/viewer``; Leaflet's come from the ``xstatic-leaflet``
package. Nothing is downloaded at run time and no tile server is used: buildings and no-fly
zones are vector layers (a city's buildings canvas tiles that the page draws itself), a local
map is drawn in ``L.CRS.Simple`` (1 unit = 1 m), a GeoJSON map in lon/lat; ``/?map=<id>`` opens
a registered map.
"""

from __future__ import annotations

from pathlib import Path

import xstatic.pkg.leaflet
from fastapi import APIRouter, FastAPI
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

__all__ = ["VIEWER_DIR", "mount_viewer", "router"]

VIEWER_DIR = Path(__file__).resolve().parents[1] / "viewer"
LEAFLET_DIR = Path(xstatic.pkg.leaflet.BASE_DIR)

router = APIRouter(include_in_schema=False)


@router.get("/")
async def viewer_page() -> FileResponse:
    """The viewer's page."""
    return FileResponse(VIEWER_DIR / "index.html", media_type="text/html")


def mount_viewer(app: FastAPI) -> None:
    """Serve the page (``/``), its script and style (``/viewer``) and Leaflet (``/leaflet``)."""
    app.include_router(router)
    app.mount("/viewer", StaticFiles(directory=VIEWER_DIR), name="viewer")
    app.mount("/leaflet", StaticFiles(directory=LEAFLET_DIR), name="leaflet")
