#!/usr/bin/env python3
"""The trips' quality against LKH-3 on the 16-heading generalized TSP.

For each instance (targets uniform in a square of side r_v sqrt(n) / d, heights over 3 r_v, every
direction free), the reference is built the way the Dubins TSP literature builds it: every target
gets 16 level headings, `/v1/table` gives the optimal length between every pair of (target,
heading) poses, the Noon-Bean transform turns the generalized TSP into an asymmetric TSP, and LKH-3
(the `elkai` package; its licence is for non-commercial use, so it stays out of the product)
solves it. LKH's order and headings are then re-scored with `/v1/route` (the headings given), and
compared with `/v1/trip` on the same targets. Closed instances are roundtrips; open ones start at
target 0 and end anywhere.

    python3 -m pip install elkai
    python3 scripts/trip_quality.py target/release/csc3d [--sizes 20 50] [--seeds 10] [--references FILE]
    python3 scripts/trip_quality.py target/release/csc3d --timing 5 [--sizes 20 50 100] [--seeds 5]

`--references FILE` keeps the re-scored LKH lengths in a JSON file, read before the run and
written after each instance: LKH and its 16n x 16n table take most of a run, and the reference
changes only with the solver, so a change to the trip search alone can be measured again quickly.

Starts its own server (with the table cap raised), prints one line per instance and a table of
mean and worst ratios (trip length / LKH's re-scored length) per size and kind.

`--timing K` measures speed instead (no LKH, standard library only): each closed instance at
density 0.1 is posted K times, and each request's server-side duration is read from the
service's own /metrics (the change in `csc3d_http_request_duration_seconds_sum` of `/v1/trip`);
it prints each instance's median and, per size, the median of those.
"""

import argparse
import json
import math
import random
import statistics
import time
import urllib.error
import urllib.request

from cases import VEHICLE
from serve import start

# The vehicle's r_v, metres: va^2 / (g (eta - 1)).
R_V = VEHICLE["airspeed"] ** 2 / (VEHICLE["gravity"] * (VEHICLE["max_load_factor"] - 1.0))
HEADINGS = 16


def post(base, path, body):
    request = urllib.request.Request(base + path, json.dumps(body).encode(), {"content-type": "application/json"})
    with urllib.request.urlopen(request, timeout=900) as response:
        return json.loads(response.read())


def instance(n, density, seed):
    rng = random.Random(f"{n} {density} {seed}")
    side = R_V * math.sqrt(n) / density
    return [[rng.uniform(0, side), rng.uniform(0, side), rng.uniform(0, 3 * R_V)] for _ in range(n)]


def heading(k):
    a = 2 * math.pi * k / HEADINGS
    return [math.cos(a), math.sin(a), 0.0]


def lkh_reference(base, targets, closed):
    """LKH's order and headings on the 16-heading GTSP, re-scored with /v1/route; its length."""
    import elkai  # only here: --timing runs without it
    n = len(targets)
    poses = [{"position": p, "direction": heading(k)} for p in targets for k in range(HEADINGS)]
    lengths = post(base, "/v1/table", {"poses": poses, "vehicle": VEHICLE})["lengths"]
    finite = [x for row in lengths for x in row if x is not None]
    # LKH multiplies costs by its precision (100) in 32-bit integers and adds them up: with the
    # largest arc above about 2e6 units its gains overflow (an assertion in LinKernighan.c, at
    # n = 50 in decimetres). So the unit is a decimetre where that fits and coarser where not (a
    # few metres at n = 50); the route re-scores the answer exactly.
    unit = max(0.1, 4 * sum(sorted(finite)[-n:]) / 2e6)
    big = int(sum(sorted(finite)[-n:]) / unit) + 1
    # Noon-Bean: inside a cluster a zero-cost cycle; leaving cluster i from node k costs the edge
    # from node k + 1 (the node the tour entered by) plus a constant that makes every tour visit a
    # cluster in one go.
    m = n * HEADINGS
    penalty = big
    cost = [[4 * big] * m for _ in range(m)]
    for i in range(n):
        for k in range(HEADINGS):
            a = i * HEADINGS + k
            cost[a][i * HEADINGS + (k + 1) % HEADINGS] = 0
            entry = i * HEADINGS + (k + 1) % HEADINGS
            for j in range(n):
                if j == i:
                    continue
                for h in range(HEADINGS):
                    b = j * HEADINGS + h
                    if not closed and j == 0:
                        value = 0  # an open trip's return to target 0 is free
                    else:
                        cell = lengths[entry][b]
                        value = 2 * big if cell is None else round(cell / unit)
                    cost[a][b] = value + penalty
    tour = elkai.DistanceMatrix(cost).solve_tsp(runs=1)[:-1]
    # Each cluster's chosen heading is the node the tour enters it by.
    entries = []
    for step, node in enumerate(tour):
        previous = tour[step - 1]
        if previous // HEADINGS != node // HEADINGS:
            entries.append(node)
    start = next(k for k, e in enumerate(entries) if e // HEADINGS == 0)
    entries = entries[start:] + entries[:start]
    waypoints = [{"position": targets[e // HEADINGS], "direction": heading(e % HEADINGS)} for e in entries]
    if closed:
        waypoints.append(waypoints[0])
    route = post(base, "/v1/route", {"waypoints": waypoints, "vehicle": VEHICLE})
    return route["length"]


def trip_seconds_sum(base):
    """The server's total time on /v1/trip requests so far, from /metrics."""
    with urllib.request.urlopen(base + "/metrics", timeout=10) as response:
        for line in response.read().decode().splitlines():
            name, _, value = line.rpartition(" ")
            if name == 'csc3d_http_request_duration_seconds_sum{route="/v1/trip"}':
                return float(value)
    return 0.0


def timing(base, sizes, seeds, repeats):
    """Server-side medians of `repeats` requests of each closed instance at density 0.1."""
    print("| n | instance medians, s | median, s |\n|---|---|---|")
    for n in sizes:
        medians = []
        for seed in range(seeds):
            body = {"targets": [{"position": p} for p in instance(n, 0.1, seed)], "vehicle": VEHICLE}
            durations = []
            for _ in range(repeats):
                before = trip_seconds_sum(base)
                post(base, "/v1/trip", body)
                duration = trip_seconds_sum(base) - before
                if duration <= 0:
                    raise SystemExit("/metrics counted no time for the /v1/trip request")
                durations.append(duration)
            medians.append(statistics.median(durations))
        listed = " ".join(f"{m:.3f}" for m in medians)
        print(f"| {n} | {listed} | {statistics.median(medians):.3f} |", flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("binary")
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 50])
    parser.add_argument("--densities", type=float, nargs="+", default=[0.05, 0.1, 0.2])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--references", help="a JSON file of LKH lengths kept between runs")
    parser.add_argument("--timing", type=int, metavar="K", help="time each instance K times instead")
    args = parser.parse_args()
    references = {}
    if args.references:
        try:
            with open(args.references) as f:
                references = json.load(f)
        except FileNotFoundError:
            pass
    server, port = start(
        args.binary, "--max-table-cells", "1000000", "--request-timeout", "900",
        "--max-waypoints", "1000", "--body-limit", "100000000",
    )
    base = f"http://127.0.0.1:{port}"
    try:
        if args.timing:
            timing(base, args.sizes, args.seeds, args.timing)
            return
        ratios = {}
        failures = []
        for n in args.sizes:
            for closed in (True, False):
                for density in args.densities:
                    for seed in range(args.seeds):
                        targets = instance(n, density, seed)
                        body = {"targets": [{"position": p} for p in targets], "vehicle": VEHICLE, "roundtrip": closed}
                        started = time.perf_counter()
                        kind = "closed" if closed else "open"
                        try:
                            trip = post(base, "/v1/trip", body)
                        except urllib.error.HTTPError as e:
                            failures.append(f"n {n} {kind} d {density} seed {seed}: {e.code} {e.read().decode()[:300]}")
                            print(failures[-1], flush=True)
                            continue
                        seconds = time.perf_counter() - started
                        key = f"n {n} {kind} d {density} seed {seed}"
                        if key not in references:
                            references[key] = lkh_reference(base, targets, closed)
                            if args.references:
                                with open(args.references, "w") as f:
                                    json.dump(references, f, indent=0, sort_keys=True)
                        reference = references[key]
                        ratio = trip["length"] / reference
                        ratios.setdefault((n, closed), []).append(ratio)
                        print(f"n {n} {kind} d {density} seed {seed}: trip {trip['length']:.1f} m in {seconds:.2f} s, "
                              f"LKH {reference:.1f} m, ratio {ratio:.4f}", flush=True)
        print("\n| n | kind | instances | mean ratio | worst ratio |\n|---|---|---|---|---|")
        for (n, closed), values in sorted(ratios.items()):
            kind = "closed" if closed else "open"
            print(f"| {n} | {kind} | {len(values)} | {statistics.mean(values):.4f} | {max(values):.4f} |")
        print(f"\n{len(failures)} trips failed")
        if failures:
            raise SystemExit(1)
    finally:
        server.terminate()
        server.wait()


if __name__ == "__main__":
    main()
