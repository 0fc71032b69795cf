"""bench.ab.openapi: prose removed, differences found by place, HEAD equal to the working tree."""

from bench.ab import openapi


def test_prose_goes_and_a_property_named_description_stays():
    document = {
        "info": {"title": "skyroute", "summary": "Plans.", "description": "Long text."},
        "components": {
            "schemas": {
                "Map": {
                    "description": "A map.",
                    "properties": {"description": {"type": "string", "description": "Free text."}},
                }
            }
        },
    }
    assert openapi.without_prose(document) == {
        "info": {"title": "skyroute"},
        "components": {"schemas": {"Map": {"properties": {"description": {"type": "string"}}}}},
    }


def test_an_injected_difference_is_found_by_its_place():
    old = {"paths": {"/v1/plan": {"post": {"responses": {"200": {}, "422": {}}}}}}
    new = {"paths": {"/v1/plan": {"post": {"responses": {"200": {}, "429": {}}}}}}
    assert list(openapi.differences(old, new)) == [
        "/paths//v1/plan/post/responses/422: only in old",
        "/paths//v1/plan/post/responses/429: only in new",
    ]
    assert list(openapi.differences({"a": [1]}, {"a": [1, 2]})) == ["/a: [1] -> [1, 2]"]
    assert list(openapi.differences(old, old)) == []


def test_head_against_the_working_tree(capsys):
    assert openapi.main(["HEAD"]) == 0
    assert " 0 differences " in capsys.readouterr().out
