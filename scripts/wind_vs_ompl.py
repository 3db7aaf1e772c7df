#!/usr/bin/env python3
"""Level plans in a wind against OMPL's TrochoidStateSpace, an independent minimum-time solver.

On a level problem (both poses at one height, level directions, a horizontal wind) csc3d's
minimum-time paths are Dubins paths flown through the air mass, whose ground tracks are
trochoids: OMPL's `TrochoidStateSpace` (Techy and Woolsey's construction) solves the same
problem in the plane with the level turn radius `r_h`, over the six Dubins words (four CSC, two
CCC). Each case is a random pose pair 4 to 8 `r_v` apart in a wind of up to 0.7 V; half the winds
are tailwinds (within 30 degrees of the start-goal line, 0.4 to 0.7 V), where the virtual goal
`goal - w T` passes the start before any type arrives.

For every case it asks `/v1/plan` for the fastest candidate and OMPL for its fastest path (its
air length over V). Where the two differ by more than 1e-6 relative, it tells OMPL's CSC paths
from its CCC ones by the heading along the path (a straight holds it): where OMPL's fastest is a
CSC path, csc3d fails the case (it must fly it, as fast); where it is a CCC path (csc3d plans only
CSC), csc3d's time must not be below it. A csc3d time below OMPL's counts only where its path
holds on this script's own check (level turns of `r_h`, continuous, flown through the wind to the
goal in its direction): a path OMPL's root finding missed.
The bindings give no time for OMPL's CSC words alone, so a csc3d path faster than OMPL's CSC words
but slower than its CCC path would pass unseen. Prints each failing case, a summary, and exits 1
on any failure.

    python3 -m pip install ompl
    python3 scripts/wind_vs_ompl.py target/release/csc3d [--cases 300] [--seed 1] [--known N ...]

`--known` lists cases known to fail, reported but not counted (none at present).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import random
import sys
import urllib.request
from collections.abc import Callable

from cases import VEHICLE
from ompl import base as ob
from serve import start

#: Relative agreement asked of the two durations where both fly a CSC path.
SAME = 1e-6


def radii(vehicle: dict) -> tuple[float, float]:
    """The level and the vertical turn radius of a performance-form vehicle."""
    v, n, g = vehicle["airspeed"], vehicle["max_load_factor"], vehicle["gravity"]
    return v * v / (g * math.sqrt(n * n - 1.0)), v * v / (g * (n - 1.0))


def case(rng: random.Random, vehicle: dict) -> dict:
    """A random level problem 4 to 8 r_v long, in a tailwind (half the cases) or any wind."""
    v = vehicle["airspeed"]
    _, r_v = radii(vehicle)
    line = rng.uniform(0.0, 2.0 * math.pi)
    distance = rng.uniform(4.05, 8.0) * r_v
    if rng.random() < 0.5:
        wind_heading, speed = line + rng.uniform(-math.pi / 6, math.pi / 6), rng.uniform(0.4, 0.7) * v
    else:
        wind_heading, speed = rng.uniform(0.0, 2.0 * math.pi), rng.uniform(0.0, 0.7) * v
    h0, hf = rng.uniform(0.0, 2.0 * math.pi), rng.uniform(0.0, 2.0 * math.pi)
    goal = [distance * math.cos(line), distance * math.sin(line), 0.0]
    return {
        "start": {"position": [0.0, 0.0, 0.0], "direction": [math.cos(h0), math.sin(h0), 0.0]},
        "goal": {"position": goal, "direction": [math.cos(hf), math.sin(hf), 0.0]},
        "vehicle": vehicle,
        "wind": [speed * math.cos(wind_heading), speed * math.sin(wind_heading), 0.0],
    }


def heading(direction: list[float]) -> float:
    return math.atan2(direction[1], direction[0])


def ompl_fastest(body: dict, r_h: float) -> tuple[float, Callable[[], bool]]:
    """OMPL's fastest time for the case, and a test of whether its path has a straight (CSC): 200
    samples of the heading (each of OMPL's interpolations solves the case again, 2 ms), asked only
    where the two times differ."""
    v = body["vehicle"]["airspeed"]
    wind = body["wind"]
    space = ob.TrochoidStateSpace(r_h, math.hypot(wind[0], wind[1]) / v, math.atan2(wind[1], wind[0]))
    a, b, s = space.allocState(), space.allocState(), space.allocState()
    start, goal = body["start"], body["goal"]
    a.setXY(start["position"][0], start["position"][1])
    a.setYaw(heading(start["direction"]))
    b.setXY(goal["position"][0], goal["position"][1])
    b.setYaw(heading(goal["direction"]))
    length = space.distance(a, b)

    def has_straight() -> bool:
        # A straight holds the heading: three samples in a row with the same yaw. A turn's step
        # is length / (steps r_h) radians, a straight's zero. A straight shorter than two steps
        # is missed, and the path counted as CCC (the weaker check).
        steps = 200
        yaws = []
        for i in range(steps + 1):
            space.interpolate(a, b, i / steps, s)
            yaws.append(s.getYaw())
        turn = [math.remainder(y1 - y0, 2.0 * math.pi) for y0, y1 in itertools.pairwise(yaws)]
        quiet = 1e-3 * length / (steps * r_h)
        return any(abs(t0) < quiet and abs(t1) < quiet for t0, t1 in itertools.pairwise(turn))

    return length / v, has_straight


def rotate(p: list[float], axis: list[float], angle: float) -> list[float]:
    """`p` turned about the unit `axis` by `angle` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    k = axis
    cross = [k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2], k[0] * p[1] - k[1] * p[0]]
    dot = sum(ki * pi for ki, pi in zip(k, p))
    return [pi * c + ci * s + ki * dot * (1.0 - c) for pi, ci, ki in zip(p, cross, k)]


def arrives_level(candidate: dict, body: dict, r_h: float) -> str | None:
    """Checked from the candidate's geometry alone: both arcs level turns of radius `r_h` (the
    model OMPL plans with), the air path continuous, and flown through the wind its end at the
    goal, in the goal's direction. `None` where it holds, else what does not."""
    v, wind = body["vehicle"]["airspeed"], body["wind"]
    turns = [candidate["initial_turn"], candidate["final_turn"]]
    for turn in turns:
        if abs(abs(turn["axis"][2]) - 1.0) > 1e-9 or abs(turn["radius"] - r_h) > 1e-9 * r_h:
            return f"an arc is not a level turn of r_h: {turn}"
    first, straight, last = turns[0], candidate["straight"], turns[1]
    end_of = lambda t: [c + q for c, q in zip(t["center"], rotate([s - c for s, c in zip(t["start"], t["center"])], t["axis"], t["angle"]))]
    joints = [(end_of(first), straight["start"]), ([s + straight["length"] * d for s, d in zip(straight["start"], straight["direction"])], last["start"])]
    for a, b in joints:
        if math.dist(a, b) > 1e-6 * candidate["length"]:
            return f"the air path is broken at {a} / {b}"
    duration = candidate["duration"]
    ground = [e + w * duration for e, w in zip(end_of(last), wind)]
    miss = math.dist(ground, body["goal"]["position"])
    if miss > 1e-6 * candidate["length"] or abs(candidate["length"] - v * duration) > 1e-9 * candidate["length"]:
        return f"flown through the wind it ends {miss} m from the goal"
    # The final direction: the start's offset turned a quarter more, about the axis.
    offset = rotate([s - c for s, c in zip(last["start"], last["center"])], last["axis"], last["angle"])
    k = last["axis"]
    tangent = [k[1] * offset[2] - k[2] * offset[1], k[2] * offset[0] - k[0] * offset[2], k[0] * offset[1] - k[1] * offset[0]]
    norm = math.sqrt(sum(t * t for t in tangent))
    if math.dist([t / norm for t in tangent], body["goal"]["direction"]) > 1e-6:
        return "it arrives in another direction"
    return None


def plan(port: int, body: dict) -> dict:
    request = urllib.request.Request(
        f"http://127.0.0.1:{port}/v1/plan",
        data=json.dumps(body).encode(),
        headers={"content-type": "application/json"},
    )
    with urllib.request.urlopen(request, timeout=60) as reply:
        return json.load(reply)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("binary")
    parser.add_argument("--cases", type=int, default=300)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--known",
        type=int,
        nargs="*",
        default=[],
        help="cases known to fail (reported, not counted); one of them passing fails the run, so the list is kept true",
    )
    args = parser.parse_args()
    rng = random.Random(args.seed)
    server, port = start(args.binary)
    failures, faster, same, ccc = [], [], 0, 0
    try:
        for i in range(args.cases):
            body = case(rng, VEHICLE)
            answer = plan(port, body)
            r_h = answer["turn_radius"]["horizontal"]
            found = [c for c in answer["candidates"] if c["found"]]
            fastest = min(found, key=lambda c: c["duration"], default=None)
            ours = fastest["duration"] if fastest else None
            theirs, has_straight = ompl_fastest(body, r_h)
            if ours is not None and abs(ours - theirs) <= SAME * theirs:
                same += 1
                continue
            is_csc = has_straight()
            where = f"case {i}: csc3d {ours}, OMPL {theirs} ({'CSC' if is_csc else 'CCC'}), body {json.dumps(body)}"
            if ours is not None and ours < theirs:
                # Faster than OMPL: a path OMPL's solver missed, if it holds on its own.
                problem = arrives_level(fastest, body, r_h)
                if problem is None:
                    faster.append(where)
                else:
                    failures.append(f"{where}: {problem}")
            elif is_csc:
                failures.append(where)
            else:
                ccc += 1
                if ours is not None and ours < theirs * (1.0 - SAME):
                    failures.append(where)
    finally:
        server.kill()
    for line in faster:
        print(f"faster than OMPL, its path checked here: {line}")
    known = [f for f in failures if int(f.split(":")[0].split()[1]) in args.known]
    failures = [f for f in failures if f not in known]
    for line in known:
        print(f"failed, known: {line}")
    for line in failures:
        print(f"failed: {line}")
    mended = set(args.known) - {int(f.split(":")[0].split()[1]) for f in known}
    if mended:
        failures.append(f"known failures that passed (take them off --known): {sorted(mended)}")
        print(failures[-1])
    print(
        f"{args.cases} cases: csc3d's fastest equal to OMPL's to {SAME:g} in {same}, faster with a "
        f"path checked here in {len(faster)}; OMPL's fastest a CCC path in {ccc}; {len(known)} known "
        f"failures; {len(failures)} failed"
    )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
