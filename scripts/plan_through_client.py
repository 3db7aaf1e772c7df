#!/usr/bin/env python3
"""Plans the paper's example (Figure 4) through a Python client generated from
openapi/openapi.json by openapi-python-client, against a running service. CI type-checks the
generated client and this script with `mypy --strict` first, so the types below are the
generator's: a found candidate is a `FoundCandidate` whose `length` is a `float`, not optional.

    PYTHONPATH=<generated client dir> python3 scripts/plan_through_client.py http://127.0.0.1:8080
"""

import sys

from csc3d_client import Client
from csc3d_client.api.planning import plan
from csc3d_client.models import (
    FoundCandidate,
    MissingCandidate,
    PlanRequest,
    PlanResponse,
    Pose,
    VehiclePerformance,
)

PAPER = [742.1491, 1277.2233, 1367.9058, 1840.7200]


def main(base_url: str) -> None:
    client = Client(base_url=base_url)
    request = PlanRequest(
        start=Pose(position=[0.0, 0.0, 0.0], direction=[0.0, 1.0, 0.0]),
        goal=Pose(position=[300.0, 400.0, 500.0], direction=[0.8270, -0.3678, 0.4252]),
        vehicle=VehiclePerformance(airspeed=15.0, max_load_factor=1.2002, gravity=9.81),
    )
    response = plan.sync(client=client, body=request)
    if not isinstance(response, PlanResponse):
        sys.exit(f"FAIL: expected a PlanResponse, got {response!r}")
    lengths: list[float] = []
    for candidate in response.candidates:
        if isinstance(candidate, MissingCandidate):
            sys.exit(f"FAIL: {candidate.id} not found: {candidate.reason}")
        assert isinstance(candidate, FoundCandidate)
        lengths.append(candidate.length)
    for got, paper in zip(lengths, PAPER):
        if abs(got - paper) > 1e-4:
            sys.exit(f"FAIL: lengths {lengths} against the paper's {PAPER}")
    print(f"ok   the generated client planned the paper's example: optimal {response.optimal}, lengths {lengths}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "http://127.0.0.1:8080")
