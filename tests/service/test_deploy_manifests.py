"""deploy/: every probe path and environment variable the manifests name exists in the service."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from service.app.settings import Settings

DEPLOY = Path(__file__).resolve().parents[2] / "deploy"
DOCKERFILE = DEPLOY.parent / "Dockerfile"
CONTAINER_VARIABLES = {"PORT", "WEB_CONCURRENCY"}  # read by the Dockerfile's command


def _manifests() -> dict[str, dict[str, Any]]:
    found = {}
    for path in sorted((DEPLOY / "k8s").glob("*.yaml")):
        for document in yaml.safe_load_all(path.read_text()):
            found[f"{document['kind']}/{document['metadata']['name']}"] = document
    return found


def _compose() -> dict[str, Any]:
    return yaml.safe_load((DEPLOY / "compose.yaml").read_text())


def _container(manifests: dict[str, dict[str, Any]]) -> dict[str, Any]:
    (container,) = manifests["Deployment/skyroute"]["spec"]["template"]["spec"]["containers"]
    return container


def _known_variable(name: str) -> bool:
    if name in CONTAINER_VARIABLES:
        return name in DOCKERFILE.read_text()
    prefix = "SKYROUTE_"
    return name.startswith(prefix) and name[len(prefix) :].lower() in Settings.model_fields


def test_every_probe_path_answers_on_the_service(client):
    container = _container(_manifests())
    probes = [container[k] for k in ("startupProbe", "livenessProbe", "readinessProbe")]
    paths = {probe["httpGet"]["path"] for probe in probes}
    assert paths == {"/livez", "/readyz"}
    for path in paths:
        assert client.get(path).status_code == 200, path
    port_names = {port["name"] for port in container["ports"]}
    assert {probe["httpGet"]["port"] for probe in probes} <= port_names


def test_every_environment_variable_is_one_the_service_reads():
    manifests = _manifests()
    names = {item["name"] for item in _container(manifests)["env"]}
    for service in _compose()["services"].values():
        names |= set(service.get("environment", {}))
    names |= set(_compose()["x-replica"]["environment"])
    unknown = sorted(name for name in names if not _known_variable(name))
    assert unknown == []
    assert "SKYROUTE_REDIS_URL" in names and "SKYROUTE_STATE_DIR" in names


def test_the_redis_url_comes_from_the_secret_and_the_hpa_scales_the_deployment():
    manifests = _manifests()
    (redis_url,) = [e for e in _container(manifests)["env"] if e["name"] == "SKYROUTE_REDIS_URL"]
    reference = redis_url["valueFrom"]["secretKeyRef"]
    secret = manifests[f"Secret/{reference['name']}"]
    assert reference["key"] in secret["stringData"]
    assert Settings(redis_url=secret["stringData"][reference["key"]]).redis_url is not None
    hpa = manifests["HorizontalPodAutoscaler/skyroute"]["spec"]
    assert hpa["scaleTargetRef"] == {
        "apiVersion": "apps/v1",
        "kind": "Deployment",
        "name": "skyroute",
    }
    assert [m["resource"]["name"] for m in hpa["metrics"]] == ["cpu"]
    assert "cpu" in _container(manifests)["resources"]["requests"]  # utilisation needs a request
    service = manifests["Service/skyroute"]["spec"]
    labels = manifests["Deployment/skyroute"]["spec"]["template"]["metadata"]["labels"]
    assert service["selector"].items() <= labels.items()
    assert service["ports"][0]["targetPort"] in {p["name"] for p in _container(manifests)["ports"]}


def test_compose_has_two_replicas_on_redis_and_the_embedded_case():
    services = _compose()["services"]
    replicas = [s for s in services.values() if "SKYROUTE_REDIS_URL" in s.get("environment", {})]
    assert len(replicas) == 2
    for replica in replicas:
        host = replica["environment"]["SKYROUTE_REDIS_URL"].split("//")[1].split(":")[0]
        assert host in services and "redis" in replica["depends_on"]
    embedded = services["skyroute"]
    state_dir = embedded["environment"]["SKYROUTE_STATE_DIR"]
    assert any(volume.endswith(":" + state_dir) for volume in embedded["volumes"])
    assert "SKYROUTE_REDIS_URL" not in embedded["environment"]


def _appends_only(arguments: list[str]) -> bool:
    """Whether redis-server's arguments turn the append-only file on (``--appendonly yes``)."""
    pairs = zip(arguments, arguments[1:], strict=False)
    return ("--appendonly", "yes") in pairs


def test_redis_persists_with_the_append_only_file_in_compose_and_kubernetes():
    compose = _compose()
    redis = compose["services"]["redis"]
    assert _appends_only(redis["command"])
    volume = next(v for v in redis["volumes"] if v.endswith(":/data"))
    assert volume.split(":")[0] in compose["volumes"]  # a named volume, kept across restarts
    manifests = _manifests()
    deployment = manifests["Deployment/skyroute-redis"]["spec"]
    (container,) = deployment["template"]["spec"]["containers"]
    assert _appends_only(container["args"])
    data_dir = container["args"][container["args"].index("--dir") + 1]
    (mount,) = [m for m in container["volumeMounts"] if m["mountPath"] == data_dir]
    (volume,) = [v for v in deployment["template"]["spec"]["volumes"] if v["name"] == mount["name"]]
    claim = manifests[f"PersistentVolumeClaim/{volume['persistentVolumeClaim']['claimName']}"]
    assert "ReadWriteOnce" in claim["spec"]["accessModes"]
    assert deployment["strategy"]["type"] == "Recreate"  # never two pods on one RWO volume


@pytest.mark.parametrize("name", ["deployment.yaml", "service.yaml", "hpa.yaml", "secret.yaml"])
def test_the_required_manifests_are_there(name):
    assert (DEPLOY / "k8s" / name).is_file()
