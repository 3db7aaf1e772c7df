"""What a plan request costs the server beyond its solve, from the service's own /metrics.

Usage: python3 scripts/overhead.py [--two-writes] [--baseline OTHER] [BINARY] [RUNS] [REQUESTS]
       (defaults: target/release/csc3d, 5 runs, 3000 requests a run; --help: this text)

Starts the release server on a free port, then per run sends REQUESTS plans of the paper's
example one after another over one keep-alive connection, and reads /metrics before and after:
the mean server-side request duration of /v1/plan (csc3d_http_request_duration_seconds, from
the request's arrival in the middleware to its response head) and the mean solver time
(csc3d_solver_plan_duration_seconds). Prints both and their difference, the overhead, for each
run, the overhead as a multiple of the solve (steadier than microseconds from one machine or
spell to another, since both scale with the processor), and the medians over the runs. With
`--baseline OTHER`, another build's binary serves on a second port and the runs alternate
between the two, so both are measured in the same spell; the last line is the ratio of their
median overheads. Standard library only.

Each request goes out in one write, head and body together, as wrk sends its requests (and so
scripts/loadtest.sh's). The server's clock starts when it has read the head, so a client that sends
the body in a second write adds its own gap between the two to the server-side duration: the
handler waits for the body. Python's http.client (and so urllib3 and requests) does that, and
`--two-writes` sends the requests through it to show what such clients see.
"""

from __future__ import annotations

import http.client
import json
import os
import socket
import statistics
import subprocess
import sys

from cases import FIGURE4
from serve import start


def sums(connection: http.client.HTTPConnection) -> dict[str, float]:
    """The request-duration and solver-time sums and counts of /v1/plan."""
    connection.request("GET", "/metrics")
    response = connection.getresponse()
    text = response.read().decode()
    wanted = {
        'csc3d_http_request_duration_seconds_sum{route="/v1/plan"}': "request_sum",
        'csc3d_http_request_duration_seconds_count{route="/v1/plan"}': "request_count",
        "csc3d_solver_plan_duration_seconds_sum": "solve_sum",
        "csc3d_solver_plan_duration_seconds_count": "solve_count",
    }
    found = dict.fromkeys(wanted.values(), 0.0)
    for line in text.splitlines():
        name, _, value = line.rpartition(" ")
        if name in wanted:
            found[wanted[name]] = float(value)
    return found


def request_bytes(body: bytes) -> bytes:
    """A /v1/plan request, head and body, as one buffer."""
    head = (
        "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\ncontent-type: application/json\r\n"
        f"content-length: {len(body)}\r\n\r\n"
    )
    return head.encode() + body


class OneWrite:
    """A keep-alive connection that sends each request in one write; http.client reads the response."""

    def __init__(self, port: int, request: bytes) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=30)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.request = request

    def plan(self) -> None:
        self.sock.sendall(self.request)
        # Requests go one at a time, so nothing of the next response is read ahead.
        response = http.client.HTTPResponse(self.sock)
        response.begin()
        response.read()
        if response.status != 200:
            raise SystemExit(f"/v1/plan answered {response.status}")

    def close(self) -> None:
        self.sock.close()


class TwoWrites:
    """http.client: the head in one write, the body in the next."""

    def __init__(self, port: int, body: bytes) -> None:
        self.connection = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        self.body = body

    def plan(self) -> None:
        self.connection.request("POST", "/v1/plan", body=self.body, headers={"content-type": "application/json"})
        response = self.connection.getresponse()
        response.read()
        if response.status != 200:
            raise SystemExit(f"/v1/plan answered {response.status}")

    def close(self) -> None:
        self.connection.close()


def run(port: int, requests: int, two_writes: bool) -> tuple[float, float]:
    """Mean request and mean solve of `requests` sequential plans, microseconds."""
    metrics = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    body = json.dumps(FIGURE4).encode()
    client = TwoWrites(port, body) if two_writes else OneWrite(port, request_bytes(body))
    before = sums(metrics)
    for _ in range(requests):
        client.plan()
    after = sums(metrics)
    client.close()
    metrics.close()
    delta = {k: after[k] - before[k] for k in after}
    if delta["request_count"] != requests or delta["solve_count"] != requests:
        raise SystemExit(f"/metrics counted {delta['request_count']} requests, {delta['solve_count']} solves")
    return 1e6 * delta["request_sum"] / requests, 1e6 * delta["solve_sum"] / requests


def main() -> int:
    args = sys.argv[1:]
    if "-h" in args or "--help" in args:
        print(__doc__.strip())
        return 0
    two_writes = "--two-writes" in args
    args = [a for a in args if a != "--two-writes"]
    baseline = None
    if "--baseline" in args:
        at = args.index("--baseline")
        if at + 1 >= len(args):
            raise SystemExit("--baseline needs a binary; see --help")
        baseline = args[at + 1]
        del args[at : at + 2]
    unknown = [a for a in args if a.startswith("-")]
    if unknown:
        raise SystemExit(f"unknown option {unknown[0]}; see --help")
    binary = args[0] if len(args) > 0 else "target/release/csc3d"
    # The binary measured, then the baseline (if any); their runs alternate.
    names = [binary] + ([baseline] if baseline else [])
    for path in names:
        if not os.access(path, os.X_OK):
            raise SystemExit(f"no executable at {path}: build it with `cargo build --release`, or name one")
    try:
        runs = int(args[1]) if len(args) > 1 else 5
        requests = int(args[2]) if len(args) > 2 else 3000
    except ValueError:
        raise SystemExit(f"RUNS and REQUESTS are whole numbers, not {' '.join(args[1:3])}; see --help")
    if runs < 1 or requests < 1:
        raise SystemExit("RUNS and REQUESTS must be at least 1")
    servers: list[subprocess.Popen[bytes]] = []
    try:
        ports = []
        for name in names:
            server, port = start(name)
            servers.append(server)
            ports.append(port)
            run(port, 200, two_writes)  # warm-up
        overheads: list[list[float]] = [[] for _ in names]
        ratios: list[list[float]] = [[] for _ in names]
        # Each line names its binary only when there are two.
        labels = [f" ({name})" if baseline else "" for name in names]
        for i in range(runs):
            for k, (label, port) in enumerate(zip(labels, ports)):
                request, solve = run(port, requests, two_writes)
                overhead = request - solve
                overheads[k].append(overhead)
                ratios[k].append(overhead / solve)
                print(
                    f"run {i + 1}{label}: request {request:.1f} us, solve {solve:.1f} us, "
                    f"overhead {overhead:.1f} us ({overhead / solve:.2f} x the solve)",
                    flush=True,
                )
        for k, label in enumerate(labels):
            print(
                f"overhead median of {runs} runs{label}: {statistics.median(overheads[k]):.1f} us, "
                f"{statistics.median(ratios[k]):.2f} x the solve"
            )
        if baseline:
            print(
                f"overhead against the baseline in the same runs: "
                f"{statistics.median(overheads[0]) / statistics.median(overheads[1]):.2f} x"
            )
    finally:
        for server in servers:
            server.kill()
            server.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())
