"""The sharded table against the single request: a 300-pose table split by scripts/sharded_table.py
over 3 service processes behind one address equals, cell for cell, the table one process with
--max-table-cells raised to 90000 computes in one request; both wall times are printed.

Usage: python3 scripts/check_sharded_table.py [BINARY]   (default target/release/csc3d)

The address is a round-robin TCP proxy started here, standing in for a Kubernetes Service in front
of three replicas: each connection goes to the next process. Standard library only.
"""

from __future__ import annotations

import asyncio
import json
import os
import random
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(__file__))
import serve  # noqa: E402
import sharded_table  # noqa: E402


def start(binary: str, *flags: str) -> tuple[subprocess.Popen[bytes], int]:
    """`binary` with `flags` and a long request timeout, once it accepts connections."""
    return serve.start(binary, "--request-timeout", "600", *flags)


def round_robin_proxy(backends: list[int]) -> int:
    """A TCP proxy on a free port that sends each new connection to the next backend."""
    port = serve.free_port()
    turn = {"next": 0}

    async def pipe(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            while data := await reader.read(65536):
                writer.write(data)
                await writer.drain()
        finally:
            writer.close()

    async def handle(client_reader: asyncio.StreamReader, client_writer: asyncio.StreamWriter) -> None:
        backend = backends[turn["next"] % len(backends)]
        turn["next"] += 1
        server_reader, server_writer = await asyncio.open_connection("127.0.0.1", backend)
        await asyncio.gather(pipe(client_reader, server_writer), pipe(server_reader, client_writer))

    ready = threading.Event()

    def run() -> None:
        async def serve() -> None:
            server = await asyncio.start_server(handle, "127.0.0.1", port)
            ready.set()
            async with server:
                await server.serve_forever()

        asyncio.run(serve())

    threading.Thread(target=run, daemon=True).start()
    ready.wait(10)
    return port


def main() -> int:
    binary = sys.argv[1] if len(sys.argv) > 1 else "target/release/csc3d"
    rng = random.Random(300)
    poses = []
    for _ in range(300):
        d = [rng.uniform(-1, 1) for _ in range(3)]
        poses.append({"position": [rng.uniform(-3000, 3000), rng.uniform(-3000, 3000), rng.uniform(0, 300)], "direction": d})
    request = {"poses": poses, "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}}
    processes = []
    try:
        big, big_port = start(binary, "--max-table-cells", "90000")
        processes.append(big)
        started = time.perf_counter()
        single = sharded_table.post(f"http://127.0.0.1:{big_port}", request)
        single_s = time.perf_counter() - started
        big.kill()
        backends = []
        for _ in range(3):
            process, port = start(binary)
            processes.append(process)
            backends.append(port)
        proxy = round_robin_proxy(backends)
        started = time.perf_counter()
        sharded = sharded_table.table(f"http://127.0.0.1:{proxy}", request, concurrency=3)
        sharded_s = time.perf_counter() - started
    finally:
        for process in processes:
            process.kill()
            process.wait()
    different = [
        (key, i, j)
        for key in ("lengths", "durations", "optimal")
        for i in range(300)
        for j in range(300)
        if single[key][i][j] != sharded[key][i][j]
    ]
    cells = sum(1 for row in single["lengths"] for c in row if c is not None)
    print(f"300-pose table: one request {single_s:.2f} s; sharded over 3 processes, 3 requests at a time, {sharded_s:.2f} s")
    if different or json.dumps(single) != json.dumps(sharded):
        print(f"FAIL: {len(different)} cells differ, the first {different[:5]}")
        return 1
    print(f"ok: all 90000 cells equal ({cells} with a path), and the documents byte for byte")
    return 0


if __name__ == "__main__":
    sys.exit(main())
