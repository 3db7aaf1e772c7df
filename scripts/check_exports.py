#!/usr/bin/env python3
"""Reads every export format back with a third-party parser and compares its points with the JSON
response's, for a plan and a route in still air and in a wind (where the JSON samples, and so the
files, are over the ground) and for a trip: GeoJSON with the `geojson` package, KML with `lxml`, WPL
with pymavlink's `MAVWPLoader`, the QGroundControl plan as JSON with the fields QGC reads, CSV with
Python's `csv` module.

    python3 scripts/check_exports.py http://127.0.0.1:8080

Prints one line per check and exits 1 on the first failure, saying which check and which values.
"""

import csv
import io
import json
import sys
import tempfile
import urllib.request

import cases
import geojson
import geojson.geometry
from lxml import etree
from pymavlink import mavwp

BASE = sys.argv[1].rstrip("/") if len(sys.argv) > 1 else "http://127.0.0.1:8080"
ORIGIN = {"latitude": 47.397742, "longitude": 8.545594, "altitude": 488.0}
PLAN = dict(cases.FIGURE4, origin=ORIGIN, sample_step=25.0, chord_tolerance=5.0)
ROUTE = dict(cases.ROUTE, origin=ORIGIN, sample_step=25.0, chord_tolerance=5.0)
# In a wind of a third of the airspeed the samples, and so every export, are over the ground.
WIND = [4.0, -3.0, 0.2]
WIND_PLAN = dict(PLAN, wind=WIND)
WIND_ROUTE = dict(ROUTE, wind=WIND)
TRIP = dict(cases.TRIP, origin=ORIGIN, sample_step=25.0, chord_tolerance=5.0)
# Degrees and metres: the formats carry the service's numbers in full, so agreement is to rounding.
DEG, METRES = 1e-9, 1e-6


def fail(what):
    print(f"FAIL: {what}")
    sys.exit(1)


def ok(what):
    print(f"ok   {what}")


def post(path, body, fmt=None):
    url = BASE + path + (f"?format={fmt}" if fmt else "")
    request = urllib.request.Request(url, json.dumps(body).encode(), {"content-type": "application/json"})
    with urllib.request.urlopen(request) as response:
        return response.headers.get("content-type"), response.read().decode()


def close(a, b, tolerance):
    return all(abs(x - y) <= tolerance for x, y in zip(a, b)) and len(a) == len(b)


def same_points(what, got, expected):
    """`got` and `expected` as lists of (lat, lon, alt)."""
    if len(got) != len(expected):
        fail(f"{what}: {len(got)} points read back, the JSON has {len(expected)}")
    for i, (g, e) in enumerate(zip(got, expected)):
        if not (close(g[:2], e[:2], DEG) and abs(g[2] - e[2]) <= METRES):
            fail(f"{what}: point {i} read back as {g}, the JSON has {e}")
    ok(f"{what}: {len(got)} points match the JSON response's")


def json_tracks(path, body):
    """Per path name: the JSON response's samples as (lat, lon, alt), and the whole samples."""
    _, text = post(path, body)
    response = json.loads(text)
    if path == "/v1/plan":
        found = [c for c in response["candidates"] if c["found"]]
        return response, {c["id"]: c["samples"] for c in found}
    return response, {"route": response["samples"]}


def geodetic(samples):
    return [tuple(s["geodetic"]) for s in samples]


def check_geojson(path, body, tracks):
    content_type, text = post(path, body, "geojson")
    if content_type != "application/geo+json":
        fail(f"{path} geojson: content type {content_type}")
    collection = geojson.loads(text)
    if not collection.is_valid:
        fail(f"{path} geojson: not valid: {collection.errors()}")
    lines = [f for f in collection["features"] if f["geometry"]["type"] == "LineString"]
    for feature in lines:
        name = feature["properties"]["id"]
        got = [(lat, lon, alt) for lon, lat, alt in feature["geometry"]["coordinates"]]
        same_points(f"{path} geojson {name} ([lon, lat, alt])", got, geodetic(tracks[name]))
    if {f["properties"]["id"] for f in lines} != set(tracks):
        fail(f"{path} geojson: lines {[f['properties']['id'] for f in lines]} against {list(tracks)}")
    points = [f for f in collection["features"] if f["geometry"]["type"] == "Point"]
    if path == "/v1/route" and len(points) != len(body["waypoints"]):
        fail(f"{path} geojson: {len(points)} waypoint Points for {len(body['waypoints'])} waypoints")
    # A roundtrip's route returns to its first target: one Point more than targets.
    if path == "/v1/trip" and len(points) != len(body["targets"]) + 1:
        fail(f"{path} geojson: {len(points)} waypoint Points for {len(body['targets'])} targets and the return")


def check_kml(path, body, tracks):
    content_type, text = post(path, body, "kml")
    if content_type != "application/vnd.google-earth.kml+xml":
        fail(f"{path} kml: content type {content_type}")
    root = etree.fromstring(text.encode())
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    placemarks = root.findall(".//k:Placemark", ns)
    lines = [p for p in placemarks if p.find("k:LineString", ns) is not None]
    for placemark in lines:
        name = placemark.findtext("k:name", namespaces=ns)
        mode = placemark.findtext("k:LineString/k:altitudeMode", namespaces=ns)
        if mode != "absolute":
            fail(f"{path} kml {name}: altitudeMode {mode}")
        text = placemark.findtext("k:LineString/k:coordinates", namespaces=ns)
        got = []
        for triple in text.split():
            lon, lat, alt = map(float, triple.split(","))
            got.append((lat, lon, alt))
        same_points(f"{path} kml {name}", got, geodetic(tracks[name]))
    if len(lines) != len(tracks):
        fail(f"{path} kml: {len(lines)} line Placemarks for {len(tracks)} paths")


def check_missions(path, body, tracks):
    """QGC plan and WPL: the same items; the first at the start, the last at the goal."""
    _, text = post(path, body, "qgc")
    plan = json.loads(text)
    if plan.get("fileType") != "Plan" or plan.get("version") != 1:
        fail(f"{path} qgc: fileType {plan.get('fileType')} version {plan.get('version')}")
    mission = plan["mission"]
    home = mission["plannedHomePosition"]
    if not close(home, [ORIGIN["latitude"], ORIGIN["longitude"], ORIGIN["altitude"]], 1e-12):
        fail(f"{path} qgc: plannedHomePosition {home}")
    items = mission["items"]
    for i, item in enumerate(items):
        if item["command"] != 16 or item["frame"] != 3 or len(item["params"]) != 7:
            fail(f"{path} qgc item {i}: command {item['command']} frame {item['frame']} params {item['params']}")
    qgc_points = [(it["params"][4], it["params"][5], it["params"][6] + ORIGIN["altitude"]) for it in items]
    ok(f"{path} qgc: fileType Plan, {len(items)} NAV_WAYPOINT items in frame 3, home at the origin")

    _, text = post(path, body, "wpl")
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write(text)
    loader = mavwp.MAVWPLoader()
    count = loader.load(f.name)
    if count != len(items) + 1:
        fail(f"{path} wpl: pymavlink read {count} items, the plan has {len(items)} + home")
    home_wp = loader.wp(0)
    if not close((home_wp.x, home_wp.y, home_wp.z), qgc_points[0][:2] + (ORIGIN["altitude"],), 1e-6):
        fail(f"{path} wpl: home {home_wp}")
    wpl_points = []
    for i in range(1, count):
        wp = loader.wp(i)
        if wp.command != 16 or wp.frame != 3:
            fail(f"{path} wpl item {i}: command {wp.command} frame {wp.frame}")
        wpl_points.append((wp.x, wp.y, wp.z + ORIGIN["altitude"]))
    # pymavlink keeps x and y as float32-rounded ints in some versions: compare to a centimetre.
    for i, (a, b) in enumerate(zip(wpl_points, qgc_points)):
        if not (close(a[:2], b[:2], 1e-6) and abs(a[2] - b[2]) <= 1e-2):
            fail(f"{path} wpl item {i + 1}: {a} against the QGC plan's {b}")
    ok(f"{path} wpl: pymavlink read home + {count - 1} items, the same as the QGC plan")

    flown = tracks[mission_track(path, body)]
    start, goal = flown[0]["geodetic"], flown[-1]["geodetic"]
    if not (close(qgc_points[0][:2], start[:2], DEG) and close(qgc_points[-1][:2], goal[:2], DEG)):
        fail(f"{path} missions: first {qgc_points[0]} / last {qgc_points[-1]} against start {start} / goal {goal}")
    if abs(qgc_points[0][2] - start[2]) > METRES or abs(qgc_points[-1][2] - goal[2]) > METRES:
        fail(f"{path} missions: altitudes {qgc_points[0][2]}, {qgc_points[-1][2]} against {start[2]}, {goal[2]}")
    ok(f"{path} missions: the first item is the start and the last the goal")


def mission_track(path, body):
    if path != "/v1/plan":
        return "route"
    _, text = post(path, body)
    return json.loads(text)["optimal"]


def check_csv(path, body, tracks, response):
    content_type, text = post(path, body, "csv")
    if not content_type.startswith("text/csv"):
        fail(f"{path} csv: content type {content_type}")
    rows = list(csv.DictReader(io.StringIO(text)))
    expected_header = "candidate,s,t,x,y,z,dx,dy,dz,climb_angle,latitude,longitude,altitude"
    if text.splitlines()[0] != expected_header:
        fail(f"{path} csv: header {text.splitlines()[0]}")
    if path == "/v1/plan":
        for name, samples in tracks.items():
            got = [r for r in rows if r["candidate"] == name]
            check_rows(f"{path} csv {name}", got, samples)
    else:
        legs = [leg["optimal"] for leg in response["legs"]]
        for row, sample in zip(rows, tracks["route"]):
            if row["candidate"] != legs[sample["leg"]]:
                fail(f"{path} csv: row at s = {row['s']} names {row['candidate']}, leg {sample['leg']} flies {legs[sample['leg']]}")
        check_rows(f"{path} csv", rows, tracks["route"])


def check_rows(what, rows, samples):
    if len(rows) != len(samples):
        fail(f"{what}: {len(rows)} rows, the JSON has {len(samples)} samples")
    for row, sample in zip(rows, samples):
        local = [float(row[k]) for k in ("x", "y", "z")]
        geo = [float(row[k]) for k in ("latitude", "longitude", "altitude")]
        if not (close([float(row["s"])], [sample["s"]], 1e-9) and close(local, sample["position"], 1e-9)):
            fail(f"{what}: row {row} against sample {sample}")
        if not close(geo, sample["geodetic"], 1e-9) or not close([float(row["t"])], [sample["t"]], 1e-9):
            fail(f"{what}: geodetic or t of row {row} against sample {sample}")
    ok(f"{what}: {len(rows)} rows match the JSON samples (s, t, position, geodetic)")


def main():
    # The geojson package rounds coordinates to 6 decimals (about 0.1 m) when it builds geometries;
    # the service writes them in full, and the comparison is of the full numbers.
    geojson.geometry.DEFAULT_PRECISION = 17
    requests = (
        ("/v1/plan", PLAN),
        ("/v1/route", ROUTE),
        ("/v1/plan", WIND_PLAN),
        ("/v1/route", WIND_ROUTE),
        ("/v1/trip", TRIP),
    )
    for path, body in requests:
        response, tracks = json_tracks(path, body)
        check_geojson(path, body, tracks)
        check_kml(path, body, tracks)
        check_missions(path, body, tracks)
        check_csv(path, body, tracks, response)
    print("all exports read back")


if __name__ == "__main__":
    main()
