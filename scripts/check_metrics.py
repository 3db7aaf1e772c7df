"""/metrics read by the Prometheus project's own Python parsers, and its counters checked to move
as the requests sent say they must.

Usage: python scripts/check_metrics.py BASE_URL   (a running server no other client is using)
"""

from __future__ import annotations

import json
import sys
import urllib.error
import urllib.request
from typing import Any

from cases import FIGURE4
from prometheus_client.openmetrics.parser import text_string_to_metric_families as parse_openmetrics
from prometheus_client.parser import text_string_to_metric_families as parse_prometheus


def check(condition: bool, what: str) -> None:
    print(("ok: " if condition else "FAIL: ") + what)
    if not condition:
        raise SystemExit(1)


def post(base: str, path: str, body: Any) -> int:
    request = urllib.request.Request(base + path, data=json.dumps(body).encode(), headers={"content-type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            response.read()
            return int(response.status)
    except urllib.error.HTTPError as e:
        return int(e.code)


def scrape(base: str) -> dict[tuple[str, tuple[tuple[str, str], ...]], float]:
    with urllib.request.urlopen(base + "/metrics", timeout=10) as response:
        content_type = response.headers["content-type"]
        text = response.read().decode()
    check(content_type.startswith("application/openmetrics-text"), f"content type {content_type}")
    samples = {}
    for family in parse_openmetrics(text):
        for s in family.samples:
            samples[(s.name, tuple(sorted(s.labels.items())))] = s.value
    classic = sum(len(f.samples) for f in parse_prometheus(text.replace("# EOF\n", "")))
    check(classic > 0 and len(samples) > 0, f"parsed: {len(samples)} samples (OpenMetrics parser), {classic} (Prometheus text parser)")
    return samples


def value(samples: dict[tuple[str, tuple[tuple[str, str], ...]], float], name: str, **labels: str) -> float:
    return samples.get((name, tuple(sorted(labels.items()))), 0.0)


def main() -> int:
    base = sys.argv[1].rstrip("/")
    before = scrape(base)
    plans = [post(base, "/v1/plan", FIGURE4) for _ in range(3)]
    too_close = dict(FIGURE4, goal={"position": [1, 1, 1], "direction": [1, 0, 0]})
    refused = post(base, "/v1/plan", too_close)
    route = post(base, "/v1/route", {"waypoints": [{"position": [0, 0, 0]}, {"position": [600, 300, 50]}], "vehicle": FIGURE4["vehicle"]})
    check(plans == [200, 200, 200] and refused == 422 and route == 200, f"requests: plans {plans}, too close {refused}, route {route}")
    after = scrape(base)

    def moved(name: str, **labels: str) -> float:
        return value(after, name, **labels) - value(before, name, **labels)

    cases = [
        ("csc3d_http_requests_total", {"route": "/v1/plan", "method": "POST", "status": "200"}, 3),
        ("csc3d_http_requests_total", {"route": "/v1/plan", "method": "POST", "status": "422"}, 1),
        ("csc3d_http_requests_total", {"route": "/v1/route", "method": "POST", "status": "200"}, 1),
        ("csc3d_http_request_duration_seconds_count", {"route": "/v1/plan"}, 4),
        ("csc3d_solver_plan_duration_seconds_count", {}, 3),
        ("csc3d_solver_candidates_found_total", {"type": "CSC1"}, 3),
        ("csc3d_solver_candidates_found_total", {"type": "CSC4"}, 3),
        ("csc3d_problems_total", {"problem": "infeasible-distance"}, 1),
        ("csc3d_mission_plans_count", {"route": "/v1/route"}, 1),
    ]
    for name, labels, want in cases:
        got = moved(name, **labels)
        check(got == want, f"{name}{labels} moved by {got:g} (want {want})")
    check(value(after, "csc3d_http_requests_in_flight") >= 0, "in-flight gauge present")
    check(("csc3d_log_lines_dropped_total", ()) in after, "log lines dropped counter present")
    print("metrics: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
