"""/docs and /redoc work offline: every asset they load comes from the app itself."""

from __future__ import annotations

import re

import pytest

# Everything a page makes the browser load: src/href attributes, Swagger UI's spec url,
# ReDoc's spec-url.
_LOADED = re.compile(r"""(?:\bsrc|\bhref|\bspec-url)=["']([^"']+)["']|\burl:\s*'([^']+)'""")


def _loaded(html: str) -> list[str]:
    return [a or b for a, b in _LOADED.findall(html)]


@pytest.mark.parametrize(
    ("page", "expected"),
    [
        ("/docs", {"swagger-ui-bundle.js", "swagger-ui.css", "favicon.png", "openapi.json"}),
        ("/redoc", {"redoc.standalone.js", "favicon.png", "openapi.json"}),
    ],
)
def test_docs_pages_load_every_asset_from_the_app(client, page, expected):
    response = client.get(page)
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/html")
    html = response.text
    assert "://" not in html  # no CDN, no web fonts, no online validator
    urls = _loaded(html)
    assert {url.rsplit("/", 1)[-1] for url in urls} == expected
    for url in urls:
        assert url.startswith("/") and not url.startswith("//"), url
        asset = client.get(url)
        assert asset.status_code == 200, url
        assert len(asset.content) > 100, url  # a real file, not an empty stand-in


def test_swagger_ui_validator_badge_is_off(client):
    # Swagger UI's default validatorUrl is an online service the page would call.
    assert '"validatorUrl": null' in client.get("/docs").text


def test_asset_types(client):
    script = client.get("/docs-assets/swagger-ui-bundle.js").headers["content-type"]
    assert script.startswith(("text/javascript", "application/javascript"))
    assert client.get("/docs-assets/swagger-ui.css").headers["content-type"].startswith("text/css")


def test_oauth2_redirect_page_is_served(client):
    response = client.get("/docs/oauth2-redirect")
    assert response.status_code == 200
    assert "://" not in response.text
