"""Starting a csc3d server for the scripts that measure or check one: on a free port of
127.0.0.1, returned once it accepts connections. Standard library only."""

from __future__ import annotations

import os
import socket
import subprocess
import time


def free_port() -> int:
    """A port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start(binary: str, *flags: str) -> tuple[subprocess.Popen[bytes], int]:
    """`binary` with `flags`, serving on a free port of 127.0.0.1 (its log silenced), once it
    accepts connections; exits with a message if it has not within 10 s, or has stopped."""
    port = free_port()
    env = dict(os.environ, HOST="127.0.0.1", PORT=str(port), RUST_LOG="warn")
    server = subprocess.Popen([binary, *flags], env=env, stderr=subprocess.DEVNULL)
    deadline = time.time() + 10
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return server, port
        except OSError:
            if time.time() > deadline or server.poll() is not None:
                server.kill()
                raise SystemExit(f"{binary} did not start")
            time.sleep(0.05)
