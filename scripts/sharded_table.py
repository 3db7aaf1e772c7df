"""A /v1/table larger than one request may ask for, computed as row shards over several requests.

Usage: python3 scripts/sharded_table.py URL REQUEST.json [--concurrency N] [--max-cells C]
       (defaults: 3 concurrent requests, shards of at most 10000 cells, the service's default
       --max-table-cells)

REQUEST.json is a /v1/table request (`poses`, `vehicle`, and optionally `sources` and
`destinations`). Its rows are split into shards of at most C cells each (len(rows) x
len(destinations)), sent as `sources` subsets of the same request, N at a time, each on a new
connection, to URL: the address of a Kubernetes Service (or any load balancer) in front of the
replicas, which spreads connections over them. The shards' rows are put back in order, and the
whole table is printed as the JSON a single request would have answered (`lengths`, `durations`
with a known airspeed, `optimal`, `turn_radius`). Every cell is the single request's, to the bit:
a cell depends only on its two poses. Standard library only; `table()` is importable.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import http.client
import json
import sys
import urllib.parse
from typing import Any


def post(url: str, body: dict[str, Any], timeout: float = 600) -> dict[str, Any]:
    """One POST on a connection of its own (so that a load balancer may send it anywhere)."""
    parts = urllib.parse.urlsplit(url)
    connection = http.client.HTTPConnection(parts.hostname or "127.0.0.1", parts.port or 80, timeout=timeout)
    try:
        connection.request("POST", "/v1/table", body=json.dumps(body), headers={"content-type": "application/json"})
        response = connection.getresponse()
        payload = response.read()
        if response.status != 200:
            raise RuntimeError(f"/v1/table answered {response.status}: {payload[:500]!r}")
        return json.loads(payload)
    finally:
        connection.close()


def table(url: str, request: dict[str, Any], concurrency: int = 3, max_cells: int = 10_000) -> dict[str, Any]:
    """The table of `request`, computed in row shards of at most `max_cells` cells."""
    n = len(request["poses"])
    rows = request.get("sources", list(range(n)))
    columns = request.get("destinations", list(range(n)))
    per_shard = max(1, max_cells // max(1, len(columns)))
    # At least `concurrency` shards, so that every request in flight has a share.
    per_shard = min(per_shard, max(1, -(-len(rows) // concurrency)))
    shards = [rows[i : i + per_shard] for i in range(0, len(rows), per_shard)]
    with concurrent.futures.ThreadPoolExecutor(max_workers=concurrency) as pool:
        answers = list(pool.map(lambda shard: post(url, dict(request, sources=shard, destinations=columns)), shards))
    keys = ["lengths", "durations", "optimal"] if "durations" in answers[0] else ["lengths", "optimal"]
    whole: dict[str, Any] = {key: [] for key in keys}
    for answer in answers:
        for key in whole:
            whole[key].extend(answer[key])
    whole["turn_radius"] = answers[0]["turn_radius"]
    return whole


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("url")
    parser.add_argument("request")
    parser.add_argument("--concurrency", type=int, default=3)
    parser.add_argument("--max-cells", type=int, default=10_000)
    args = parser.parse_args()
    with open(args.request) as f:
        request = json.load(f)
    json.dump(table(args.url, request, args.concurrency, args.max_cells), sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
