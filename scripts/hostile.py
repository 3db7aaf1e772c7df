"""Hostile and careless clients against a release server: each scenario starts its own server.

Usage: python3 scripts/hostile.py BINARY [SCENARIO ...]   (default: all, in the order below)

Scenarios, each printing its figures and failing with what it measured:
  stderr-pipe   stderr is a pipe nobody reads: 5000 requests in a row all succeed, and past the
                log queue (8192 lines) the dropped lines are counted in /metrics
  slowloris     1000 connections send headers a byte a second: all are cut off within the
                header timeout (+1 s), while a normal client's plan p99 stays < 20 ms
  big-headers   2000 connections each hold 300 KB of unfinished headers: peak RSS < 200 MB
  shutdown      SIGTERM with 1000 idle keep-alive connections, a half-sent request and plans and
                routes under load: /readyz is 503 within 100 ms (with a drain delay), every request
                sent completes, exit 0 within delay + grace + 1 s (delay 1 s, then the default 0)
  flood         32 connections flood the most expensive valid requests: /healthz p99 < 50 ms and
                the paper's example is still answered; with a 0.05 ms timeout an expensive plan is
                a 503 problem and its CPU work stops (the CPU time of the threads plans run on)
  amplification a 1 MB unknown key is a 422 of at most 16 KB
  early-answers clients that write their whole body before reading (Python's http.client) get
                the answer sent before the body was read, never a broken pipe: 20 POSTs each of
                2, 3, 16 and 64 MB (413 on the declared length), 16 MB chunked (413 while
                reading), 16 MB of text/plain (415), a 64 KB head followed by a body (431); and
                `Expect: 100-continue` uploads nothing before the 413
  never-reads   32 clients send bodies of up to 1 GB and never read: each is disconnected within
                the lingering close's bounds (2 s, 64 MiB), while /healthz p99 stays < 50 ms

Standard library only.
"""

from __future__ import annotations

import http.client
import json
import os
import resource
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from cases import FIGURE4
from serve import free_port

# Near-collinear with opposite headings (the start heads away from the goal, which heads back):
# nearcoll case 480 of `seeding_stress` (seed 42), the slowest plan of its 500-case runs and
# within a tenth of the slowest of the 5 000 configurations it draws from its costliest families
# (nearcoll, nearcoll5, uturn, uturn2, vplane; 1 000 each: nearcoll case 565). About 0.3-0.4 ms
# of CPU per request (0.6 ms before the seeding ran in AVX2), 40x the paper's example in the solver's
# instructions.
NEAR_COLLINEAR = {
    "start": {"position": [0, 0, 0], "direction": [-0.8114296956672175, 0.58168578844542, -0.05677580919755219]},
    "goal": {
        "position": [-320.8484113839874, 231.6847093358498, -19.619932904189245],
        "direction": [0.8100241427717116, -0.5843088875050644, 0.04943695085204631],
    },
    "vehicle": {"horizontal_turn_radius": 38.55727965852146, "vertical_turn_radius": 60.51589210102087},
}
# A request timeout well below that plan's solver time: the solver looks at the deadline between
# the seeding's charts and every few seeds, so some of the plan runs past any timeout. The plan
# now takes 0.15 to 0.3 ms of CPU (0.35 ms when the timeout was set to 0.1 ms), so 0.1 ms was no
# longer well below it: a CI run measured 0.10 ms with it against 0.15 ms to completion.
SHORT_TIMEOUT = "0.00005"
# Requests per batch of a CPU measurement, and batches: the kernel counts a process's CPU time in
# 10 ms ticks, so 200 requests of 0.3 ms read in steps of 0.05 ms, a sixth of the plan; 1000 in
# steps of 0.01 ms. A single batch also varied by half with the machine's load (batches of 400
# read -0.03 to 0.35 ms on one run).
CPU_REQUESTS = 1000
CPU_BATCHES = 5

# The costliest request the default limits allow: 100 waypoints, every direction free.
EXPENSIVE_ROUTE = {
    "waypoints": [{"position": [600.0 * i, 300.0 * (i % 2), 20.0 * (i % 3)]} for i in range(100)],
    "vehicle": {"horizontal_turn_radius": 30, "vertical_turn_radius": 90},
}


class Failed(Exception):
    pass


def check(condition: bool, what: str) -> None:
    print(("ok: " if condition else "FAIL: ") + what, flush=True)
    if not condition:
        raise Failed(what)


def raise_fd_limit() -> None:
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))


class Server:
    """A release server on a free port, with the given flags and stderr."""

    def __init__(self, binary: str, *flags: str, stderr: Any = subprocess.DEVNULL, env: dict[str, str] | None = None):
        self.port = free_port()
        environment = dict(os.environ, HOST="127.0.0.1", PORT=str(self.port), RUST_LOG="info", **(env or {}))
        self.process = subprocess.Popen([binary, *flags], stderr=stderr, env=environment, preexec_fn=raise_fd_limit)
        deadline = time.time() + 10
        while time.time() < deadline:
            try:
                if self.get("/healthz")[0] == 200:
                    return
            except OSError:
                time.sleep(0.05)
        raise Failed("the server did not start")

    def request(self, method: str, path: str, body: Any = None, timeout: float = 30) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
            headers = {"content-type": "application/json"} if data is not None else {}
            connection.request(method, path, body=data, headers=headers)
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()

    def get(self, path: str) -> tuple[int, bytes]:
        return self.request("GET", path, timeout=5)

    def plan_cpu_seconds(self) -> float:
        """CPU time of the threads where plans run: the tokio workers (`csc3d-worker`), which
        answer a plain JSON plan themselves, and the compute pool's (`csc3d-compute-N`)."""
        ticks = 0
        for tid in os.listdir(f"/proc/{self.process.pid}/task"):
            try:
                stat = open(f"/proc/{self.process.pid}/task/{tid}/stat").read()
            except OSError:
                continue
            name = stat[stat.index("(") + 1 : stat.rindex(")")]
            if name.startswith(("csc3d-compute", "csc3d-worker")):
                fields = stat.rsplit(")", 1)[1].split()
                ticks += int(fields[11]) + int(fields[12])
        return ticks / os.sysconf("SC_CLK_TCK")

    def peak_rss_mb(self) -> float:
        for line in open(f"/proc/{self.process.pid}/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
        raise Failed("no VmHWM")

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


def timed(server: Server, body: Any, path: str = "/v1/plan") -> tuple[int, float]:
    started = time.perf_counter()
    status, _ = server.request("POST", path, body)
    return status, 1000 * (time.perf_counter() - started)


def p99(samples: list[float]) -> float:
    return statistics.quantiles(samples, n=100)[98] if len(samples) >= 2 else max(samples)


def background(target: Callable[[], None], count: int) -> list[threading.Thread]:
    threads = [threading.Thread(target=target, daemon=True) for _ in range(count)]
    for t in threads:
        t.start()
    return threads


def stderr_pipe(binary: str) -> None:
    read_end, write_end = os.pipe()  # nobody reads read_end
    server = Server(binary, stderr=write_end)
    try:
        connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
        body = json.dumps(FIGURE4).encode()
        ok = 0
        started = time.time()
        for _ in range(5000):
            connection.request("POST", "/v1/plan", body=body, headers={"content-type": "application/json"})
            response = connection.getresponse()
            response.read()
            ok += response.status == 200
        elapsed = time.time() - started
        check(ok == 5000, f"5000 requests with stderr a full pipe: {ok} answered 200 in {elapsed:.1f} s")
        # Past the log queue's 8192 lines, lines are dropped, and counted.
        for _ in range(5000):
            connection.request("POST", "/v1/plan", body=body, headers={"content-type": "application/json"})
            connection.getresponse().read()
        status, metrics = server.get("/metrics")
        dropped = next(
            float(line.split()[-1]) for line in metrics.decode().splitlines() if line.startswith("csc3d_log_lines_dropped_total")
        )
        check(dropped > 0, f"dropped log lines are counted: csc3d_log_lines_dropped_total = {dropped:.0f}")
    finally:
        server.stop()
        os.close(read_end)
        os.close(write_end)


def slowloris(binary: str) -> None:
    timeout = 5.0
    server = Server(binary, "--header-timeout", str(timeout))
    try:
        sockets = []
        for _ in range(1000):
            s = socket.create_connection(("127.0.0.1", server.port))
            s.setblocking(False)
            sockets.append(s)
        opened = time.time()
        closed_at: dict[int, float] = {}
        latencies: list[float] = []
        stop = threading.Event()

        def normal_client() -> None:
            while not stop.is_set():
                status, ms = timed(server, FIGURE4)
                if status == 200:
                    latencies.append(ms)
                time.sleep(0.01)

        background(normal_client, 1)
        head = b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nX-Slow: " + b"a" * 100
        position = 0
        while len(closed_at) < len(sockets) and time.time() - opened < timeout + 5:
            for i, s in enumerate(sockets):
                if i in closed_at:
                    continue
                try:
                    if s.recv(1) == b"":
                        closed_at[i] = time.time() - opened
                        continue
                except BlockingIOError:
                    pass
                except OSError:
                    closed_at[i] = time.time() - opened
                    continue
                try:
                    s.send(head[position % len(head) : position % len(head) + 1])
                except OSError:
                    closed_at[i] = time.time() - opened
            position += 1
            time.sleep(1)
        stop.set()
        latest = max(closed_at.values(), default=float("inf"))
        check(
            len(closed_at) == 1000 and latest <= timeout + 1,
            f"slowloris: {len(closed_at)}/1000 connections cut off, the last after {latest:.1f} s (header timeout {timeout} s)",
        )
        check(
            len(latencies) > 50 and p99(latencies) < 20,
            f"a normal client meanwhile: {len(latencies)} plans, p99 {p99(latencies):.2f} ms (< 20 ms)",
        )
        for s in sockets:
            s.close()
    finally:
        server.stop()


def big_headers(binary: str) -> None:
    server = Server(binary)
    try:
        before = server.peak_rss_mb()
        chunk = b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * (300 * 1024)
        sockets = []
        for _ in range(2000):
            s = socket.socket()
            s.setblocking(False)
            try:
                s.connect(("127.0.0.1", server.port))
            except BlockingIOError:
                pass
            sockets.append(s)
        sent = [0] * len(sockets)
        started = time.time()
        while time.time() - started < 8:
            progress = False
            for i, s in enumerate(sockets):
                if sent[i] >= len(chunk):
                    continue
                try:
                    n = s.send(chunk[sent[i] : sent[i] + 65536])
                    sent[i] += n
                    progress = progress or n > 0
                except (BlockingIOError, InterruptedError):
                    pass
                except OSError:
                    sent[i] = len(chunk)  # refused or reset: the server let go of it
            if not progress:
                time.sleep(0.1)
        peak = server.peak_rss_mb()
        status, _ = server.get("/healthz")
        for s in sockets:
            s.close()
        check(
            peak < 200,
            f"2000 connections x 300 KB of unfinished headers: peak RSS {peak:.0f} MB (at start {before:.0f} MB, < 200 MB)",
        )
        check(status == 200, "the server still answers /healthz")
    finally:
        server.stop()


def shutdown(binary: str) -> None:
    # With a drain delay: /readyz must be 503 at once while new connections are still served.
    shutdown_once(binary, delay=1.0)
    # With the default delay of 0: accepting stops at once, exit within grace + 1 s.
    shutdown_once(binary, delay=0.0)


def shutdown_once(binary: str, delay: float) -> None:
    grace = 3.0
    server = Server(binary, "--shutdown-grace", str(grace), "--shutdown-delay", str(delay), stderr=subprocess.PIPE)
    # The server's log is read at the end; a thread drains it meanwhile so that it never fills.
    lines: list[str] = []
    drain = threading.Thread(target=lambda: lines.extend(l.decode() for l in server.process.stderr), daemon=True)
    drain.start()
    try:
        idle = []
        for _ in range(1000):
            c = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
            c.request("GET", "/healthz")
            c.getresponse().read()
            idle.append(c)  # kept open: an idle keep-alive connection
        half = socket.create_connection(("127.0.0.1", server.port))
        half.sendall(b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n")
        results: list[tuple[float, str]] = []
        stop = threading.Event()

        def load(body: Any, path: str) -> Callable[[], None]:
            def run() -> None:
                while not stop.is_set():
                    try:
                        status, _ = server.request("POST", path, body, timeout=30)
                        results.append((time.time(), str(status)))
                    except ConnectionRefusedError:
                        results.append((time.time(), "refused"))  # after accepting stopped: never sent
                        time.sleep(0.05)
                    except OSError as e:
                        results.append((time.time(), f"broken: {e!r}"))

            return run

        # Plans, and routes of 12 legs (about 100 ms each) so that some are in flight at SIGTERM.
        threads = background(load(FIGURE4, "/v1/plan"), 4) + background(load(EXPENSIVE_ROUTE_SMALL, "/v1/route"), 4)
        time.sleep(1)
        signalled = time.time()
        server.process.send_signal(signal.SIGTERM)
        first_503 = None
        while delay > 0 and time.time() - signalled < delay:
            try:
                if server.get("/readyz")[0] == 503:
                    first_503 = time.time() - signalled
                    break
            except OSError:
                break
            time.sleep(0.01)
        code = server.process.wait(timeout=grace + delay + 10)
        exited = time.time() - signalled
        stop.set()
        for t in threads:
            t.join(timeout=30)
        drain.join(timeout=5)
        completed = sum(r == "200" for _, r in results)
        # A connection the kernel completed in the instant accepting stopped is reset by it before
        # the service ever sees it (TCP has no way to refuse it more politely; a load balancer
        # stops sending first, which is what --shutdown-delay and the preStop pause are for).
        stopped_accepting = signalled + delay
        at_the_door = [r for t, r in results if "reset" in r.lower() and t >= stopped_accepting]
        broken = [r for t, r in results if r not in ("200", "refused") and r not in at_the_door]
        clean = any("shut down cleanly" in line for line in lines)
        print(f"    (--shutdown-delay {delay}, --shutdown-grace {grace})")
        if delay > 0:
            check(first_503 is not None and first_503 < 0.1, f"/readyz is 503 {1000 * (first_503 or -1):.0f} ms after SIGTERM (< 100 ms)")
        check(code == 0 and clean, f"exit code after SIGTERM: {code}; the log says it shut down cleanly (no request abandoned): {clean}")
        check(
            exited <= delay + grace + 1,
            f"exited {exited:.2f} s after SIGTERM with 1000 idle connections and a half-sent request (delay {delay} + grace {grace} + 1 s)",
        )
        check(
            completed > 0 and not broken,
            f"plans and routes under load: {completed} completed, {len(broken)} broken {broken[:3]}"
            f" ({len(at_the_door)} reset by the kernel as accepting stopped, never seen by the service)",
        )
        half.close()
    finally:
        server.stop()


# Routes of 12 legs, about 100 ms each: in flight when SIGTERM comes.
EXPENSIVE_ROUTE_SMALL = {"waypoints": EXPENSIVE_ROUTE["waypoints"][:12], "vehicle": EXPENSIVE_ROUTE["vehicle"]}


def flood(binary: str) -> None:
    server = Server(binary)
    try:
        stop = threading.Event()
        answered: list[int] = []

        def flooder(body: Any, path: str) -> Callable[[], None]:
            def run() -> None:
                while not stop.is_set():
                    try:
                        answered.append(server.request("POST", path, body, timeout=60)[0])
                    except OSError:
                        answered.append(0)

            return run

        background(flooder(EXPENSIVE_ROUTE, "/v1/route"), 16)
        background(flooder(NEAR_COLLINEAR, "/v1/plan"), 16)
        time.sleep(1)
        health: list[float] = []
        plans: list[tuple[int, float]] = []
        started = time.time()
        while time.time() - started < 10:
            t = time.perf_counter()
            status, _ = server.get("/healthz")
            health.append(1000 * (time.perf_counter() - t))
            if len(health) % 10 == 0:
                plans.append(timed(server, FIGURE4))
            time.sleep(0.01)
        stop.set()
        codes = sorted(set(answered))
        check(p99(health) < 50, f"/healthz under a 32-connection flood: {len(health)} probes, p99 {p99(health):.1f} ms (< 50 ms); flood statuses {codes}")
        ok = [ms for status, ms in plans if status == 200]
        check(len(ok) == len(plans), f"the paper's example meanwhile: {len(ok)}/{len(plans)} answered 200, p99 {p99(ok):.1f} ms")
    finally:
        server.stop()
    # A short timeout: the expensive plan is a 503 and its work stops. The CPU time of the threads
    # where plans run (the workers, the compute pool) per request, less that of a request refused
    # before any solving, with the timeout against without. The two servers run side by side and are measured in alternating
    # batches, and each figure is the median of its batches, so that a slow spell of the machine
    # weighs on both alike. The whole process's CPU time, which this used to read, also holds the
    # HTTP side's, and on a noisy machine it varied by 0.2 ms a request from batch to batch, as
    # much as the plan itself; the compute threads' varied by 0.03 ms.
    too_close = dict(NEAR_COLLINEAR, goal={"position": [100, 0, 0], "direction": [1, 0, 0]})
    servers = {timeout: Server(binary, "--request-timeout", timeout) for timeout in ["10", SHORT_TIMEOUT]}
    try:

        def cpu_ms(server: Server, body: Any) -> tuple[list[int], float]:
            before = server.plan_cpu_seconds()
            statuses = [timed(server, body)[0] for _ in range(CPU_REQUESTS)]
            return statuses, (server.plan_cpu_seconds() - before) / len(statuses) * 1000

        batches: dict[str, list[float]] = {timeout: [] for timeout in servers}
        statuses: dict[str, list[int]] = {timeout: [] for timeout in servers}
        for _ in range(CPU_BATCHES):
            for timeout, server in servers.items():
                _, overhead = cpu_ms(server, too_close)
                answered, total = cpu_ms(server, NEAR_COLLINEAR)
                batches[timeout].append(total - overhead)
                statuses[timeout] += answered
        everything = CPU_BATCHES * CPU_REQUESTS
        check(
            statuses["10"].count(200) == everything,
            f"with the default timeout all {everything} near-collinear plans succeed",
        )
        _, body = servers[SHORT_TIMEOUT].request("POST", "/v1/plan", NEAR_COLLINEAR)
        problem = json.loads(body)
        check(
            statuses[SHORT_TIMEOUT].count(503) >= 0.95 * everything and problem.get("type") == "/problems/timeout",
            f"with --request-timeout {SHORT_TIMEOUT}: {statuses[SHORT_TIMEOUT].count(503)}/{everything} "
            f"near-collinear plans are a 503 {problem.get('type')}",
        )
    finally:
        for server in servers.values():
            server.stop()
    full, short = statistics.median(batches["10"]), statistics.median(batches[SHORT_TIMEOUT])
    check(
        short < 0.6 * full,
        f"plan threads' CPU per near-collinear request (less that of a refused one; median of {CPU_BATCHES} "
        f"batches of {CPU_REQUESTS}): {full:.2f} ms to completion, {short:.2f} ms with the "
        f"{float(SHORT_TIMEOUT) * 1000:g} ms timeout (the solve stops at its deadline); batches "
        f"{', '.join(f'{x:.2f}' for x in batches['10'])} and {', '.join(f'{x:.2f}' for x in batches[SHORT_TIMEOUT])}",
    )


def amplification(binary: str) -> None:
    server = Server(binary)
    try:
        body = json.dumps(dict(FIGURE4, **{"k" * 1_000_000: 1})).encode()
        status, reply = server.request("POST", "/v1/plan", body)
        check(status == 422 and len(reply) <= 16 * 1024, f"a 1 MB unknown key: {status}, {len(reply)} bytes (<= 16384)")
        many = dict(FIGURE4, **{f"unknown{i}" + "x" * 2000: i for i in range(400)})
        status, reply = server.request("POST", "/v1/plan", json.dumps(many).encode())
        check(status == 422 and len(reply) <= 16 * 1024, f"400 long unknown keys: {status}, {len(reply)} bytes (<= 16384)")
    finally:
        server.stop()


# The lingering close's default bounds (src/server.rs, `Linger`).
LINGER_SECONDS = 2.0
LINGER_BYTES = 64 << 20


def early_answers(binary: str) -> None:
    server = Server(binary)
    try:

        def post(body: Any, headers: dict[str, str], expected: int, chunked: bool = False) -> str:
            connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
            try:
                connection.request("POST", "/v1/plan", body=body, headers=headers, encode_chunked=chunked)
                response = connection.getresponse()
                document = json.loads(response.read())
                good = (
                    response.status == expected
                    and response.getheader("content-type") == "application/problem+json"
                    and document.get("status") == expected
                )
                return "ok" if good else f"{response.status} {document.get('type')}"
            except OSError as e:
                return type(e).__name__
            finally:
                connection.close()

        json_type = {"content-type": "application/json"}
        for megabytes in (2, 3, 16, 64):
            body = b" " * (megabytes * 1_000_000)
            outcomes = [post(body, json_type, 413) for _ in range(20)]
            ok = outcomes.count("ok")
            others = sorted(set(outcomes) - {"ok"})
            check(ok == 20, f"{megabytes} MB bodies over a 1 MiB limit: {ok}/20 received the 413 problem document {others}")

        def chunks() -> Any:
            for _ in range(256):
                yield b" " * 65536

        outcomes = [post(chunks(), json_type, 413, chunked=True) for _ in range(20)]
        ok = outcomes.count("ok")
        check(ok == 20, f"16 MB chunked (413 while reading): {ok}/20 received the problem {sorted(set(outcomes) - {'ok'})}")
        body = b"x" * 16_000_000
        outcomes = [post(body, {"content-type": "text/plain"}, 415) for _ in range(20)]
        ok = outcomes.count("ok")
        check(ok == 20, f"16 MB of text/plain (415): {ok}/20 received the problem {sorted(set(outcomes) - {'ok'})}")

        received = 0
        for _ in range(20):
            with socket.create_connection(("127.0.0.1", server.port), timeout=10) as s:
                head = b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 65536 + b"\r\ncontent-length: 4000000\r\n\r\n"
                try:
                    s.sendall(head + b" " * 4_000_000)
                    reply = read_all(s)
                    received += reply.startswith(b"HTTP/1.1 431") and b"application/problem+json" in reply
                except OSError:
                    pass
        check(received == 20, f"a 64 KB head and a 4 MB body, written whole before reading (431): {received}/20 received the problem")

        with socket.create_connection(("127.0.0.1", server.port), timeout=10) as s:
            s.sendall(
                b"POST /v1/plan HTTP/1.1\r\nHost: x\r\ncontent-type: application/json\r\n"
                b"content-length: 16000000\r\nexpect: 100-continue\r\n\r\n"
            )
            started = time.time()
            reply = read_all(s)
            elapsed = time.time() - started
        check(
            reply.startswith(b"HTTP/1.1 413") and b"100 Continue" not in reply and elapsed < LINGER_SECONDS,
            f"Expect: 100-continue: {reply[:12]!r}, no 100 Continue, nothing uploaded, closed after {elapsed:.2f} s",
        )
    finally:
        server.stop()


def read_all(s: socket.socket) -> bytes:
    """Everything the server sends until it closes its side."""
    parts = []
    while True:
        part = s.recv(65536)
        if not part:
            return b"".join(parts)
        parts.append(part)


# The never-reads senders, run in a process of their own so that the /healthz probes are timed
# without contending for this interpreter's lock: 32 non-blocking sockets declare a 1 GB body and
# send it as fast as the server takes it, never reading; for each, the seconds and bytes until
# the server let go of it (a reset, or a stalled send past 10 s), printed as JSON.
NEVER_READS_SENDERS = r"""
import json, selectors, socket, sys, time
port = int(sys.argv[1])
head = b"POST /v1/plan HTTP/1.1\r\nHost: x\r\ncontent-type: application/json\r\ncontent-length: 1000000000\r\n\r\n"
chunk = b" " * 65536
selector = selectors.DefaultSelector()
state = {}
for _ in range(32):
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(head)
    s.setblocking(False)
    selector.register(s, selectors.EVENT_WRITE)
    state[s] = [time.time(), 0, time.time()]
outcomes = []
while state:
    for key, _ in selector.select(timeout=0.5):
        s = key.fileobj
        try:
            state[s][1] += s.send(chunk)
            state[s][2] = time.time()
        except BlockingIOError:
            continue
        except OSError:
            started, sent, _ = state.pop(s)
            outcomes.append((time.time() - started, sent))
            selector.unregister(s)
            s.close()
    for s, (started, sent, last) in list(state.items()):
        if time.time() - last > 10:
            outcomes.append((last - started, sent, "stalled"))
            state.pop(s)
            selector.unregister(s)
            s.close()
print(json.dumps(outcomes))
"""


def never_reads(binary: str) -> None:
    server = Server(binary)
    try:
        senders = subprocess.Popen([sys.executable, "-c", NEVER_READS_SENDERS, str(server.port)], stdout=subprocess.PIPE)
        latencies, statuses = [], []
        while senders.poll() is None and len(latencies) < 5000:
            started = time.perf_counter()
            status, _ = server.get("/healthz")
            latencies.append(1000 * (time.perf_counter() - started))
            statuses.append(status)
            time.sleep(0.005)
        outcomes = json.loads(senders.communicate(timeout=60)[0])
        stalled = [o for o in outcomes if len(o) > 2]
        slowest = max(o[0] for o in outcomes)
        most = max(o[1] for o in outcomes)
        # The bytes bound, plus what the two kernels' socket buffers held.
        check(
            len(outcomes) == 32 and not stalled and slowest < LINGER_SECONDS + 1.0 and most < LINGER_BYTES + (16 << 20),
            f"32 clients that never read: {len(outcomes) - len(stalled)} disconnected ({len(stalled)} left stalled), "
            f"the last after {slowest:.2f} s, at most {most / 2**20:.1f} MiB sent (bounds {LINGER_SECONDS} s, {LINGER_BYTES >> 20} MiB)",
        )
        check(
            all(s == 200 for s in statuses) and p99(latencies) < 50,
            f"/healthz meanwhile: {statuses.count(200)}/{len(statuses)} answered, p99 {p99(latencies):.2f} ms (< 50 ms)",
        )
    finally:
        server.stop()


SCENARIOS = {
    "stderr-pipe": stderr_pipe,
    "slowloris": slowloris,
    "big-headers": big_headers,
    "shutdown": shutdown,
    "flood": flood,
    "amplification": amplification,
    "early-answers": early_answers,
    "never-reads": never_reads,
}


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    raise_fd_limit()
    binary, names = sys.argv[1], sys.argv[2:] or list(SCENARIOS)
    failed = []
    for name in names:
        print(f"--- {name}", flush=True)
        try:
            SCENARIOS[name](binary)
        except Failed:
            failed.append(name)
    print("hostile clients: " + ("all passed" if not failed else f"FAILED: {', '.join(failed)}"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
