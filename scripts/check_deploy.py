"""The Kubernetes base agrees with itself, the Dockerfile and the binary.

Usage: python scripts/check_deploy.py [RENDERED.yaml]

Checks, each failing with what it found:
- kustomization.yaml lists exactly the other manifests of deploy/kubernetes/;
- the container port, PORT and the Prometheus port annotation are the Dockerfile's EXPOSE;
- runAsUser/runAsGroup are the Dockerfile's USER; the root file system is read-only, non-root;
- the probe and scrape paths are operations of openapi/openapi.json (/healthz, /readyz, /metrics);
- terminationGracePeriodSeconds exceeds preStop pause + SHUTDOWN_DELAY + SHUTDOWN_GRACE + 1 s;
- COMPUTE_THREADS is the CPU limit; the Service, PDB and Deployment select the same pods;
- if a rendering (`kubectl kustomize deploy/kubernetes`) is given, it holds every listed resource.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
BASE = ROOT / "deploy" / "kubernetes"


def check(condition: bool, what: str) -> None:
    print(("ok: " if condition else "FAIL: ") + what)
    if not condition:
        raise SystemExit(1)


def load(name: str) -> dict[str, Any]:
    document: dict[str, Any] = yaml.safe_load((BASE / name).read_text())
    return document


def main() -> int:
    kustomization = load("kustomization.yaml")
    listed = sorted(kustomization["resources"])
    present = sorted(p.name for p in BASE.glob("*.yaml") if p.name != "kustomization.yaml")
    check(listed == present, f"kustomization.yaml lists {listed}; the directory has {present}")

    dockerfile = (ROOT / "Dockerfile").read_text()
    expose = int(re.search(r"^EXPOSE (\d+)", dockerfile, re.M).group(1))  # type: ignore[union-attr]
    user, group = map(int, re.search(r"^USER (\d+):(\d+)", dockerfile, re.M).groups())  # type: ignore[union-attr]

    deployment = load("deployment.yaml")
    pod = deployment["spec"]["template"]
    container = pod["spec"]["containers"][0]
    env = {e["name"]: e["value"] for e in container["env"]}
    port = container["ports"][0]["containerPort"]
    annotations = pod["metadata"]["annotations"]
    check(port == expose == int(env["PORT"]) == int(annotations["prometheus.io/port"]),
          f"port: container {port}, PORT {env['PORT']}, scrape {annotations['prometheus.io/port']}, Dockerfile EXPOSE {expose}")
    security = pod["spec"]["securityContext"]
    check((security["runAsUser"], security["runAsGroup"]) == (user, group),
          f"user: {security['runAsUser']}:{security['runAsGroup']}, Dockerfile USER {user}:{group}")
    check(security["runAsNonRoot"] is True and container["securityContext"]["readOnlyRootFilesystem"] is True,
          "non-root with a read-only root file system")

    operations = json.loads((ROOT / "openapi" / "openapi.json").read_text())["paths"]
    paths = {
        "liveness": container["livenessProbe"]["httpGet"]["path"],
        "readiness": container["readinessProbe"]["httpGet"]["path"],
        "startup": container["startupProbe"]["httpGet"]["path"],
        "scrape": annotations["prometheus.io/path"],
    }
    check(all("get" in operations.get(p, {}) for p in paths.values()), f"probe and scrape paths {paths} are GET operations of the binary")
    check((paths["liveness"], paths["readiness"], paths["scrape"]) == ("/healthz", "/readyz", "/metrics"),
          "liveness /healthz, readiness /readyz, scrape /metrics")

    pause = container["lifecycle"]["preStop"]["sleep"]["seconds"]
    budget = pause + float(env["SHUTDOWN_DELAY"]) + float(env["SHUTDOWN_GRACE"]) + 1
    grace = pod["spec"]["terminationGracePeriodSeconds"]
    check(grace > budget, f"terminationGracePeriodSeconds {grace} > preStop {pause} + delay + grace + 1 = {budget}")
    check(int(env["COMPUTE_THREADS"]) == int(container["resources"]["limits"]["cpu"]),
          f"COMPUTE_THREADS {env['COMPUTE_THREADS']} = CPU limit {container['resources']['limits']['cpu']}")

    selector = deployment["spec"]["selector"]["matchLabels"]
    labels = pod["metadata"]["labels"]
    service, pdb = load("service.yaml"), load("pdb.yaml")
    check(selector.items() <= labels.items() and service["spec"]["selector"] == selector == pdb["spec"]["selector"]["matchLabels"],
          f"Service, PDB and Deployment select {selector}")
    hpa = load("hpa.yaml")
    check(hpa["spec"]["scaleTargetRef"]["name"] == deployment["metadata"]["name"], "the HPA scales the Deployment")

    if len(sys.argv) > 1:
        rendered = [d for d in yaml.safe_load_all(Path(sys.argv[1]).read_text()) if d]
        kinds = sorted(d["kind"] for d in rendered)
        want = sorted(load(name)["kind"] for name in listed)
        check(kinds == want, f"the rendering holds {kinds} (listed: {want})")
    print("deploy/kubernetes: consistent")
    return 0


if __name__ == "__main__":
    sys.exit(main())
