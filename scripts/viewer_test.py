"""The viewer at /viewer, driven in a real Chromium (Debian's package) by Playwright.

Usage: python scripts/viewer_test.py BASE_URL SCREENSHOT.png

Checks, each failing with what it saw:
- the page loads, plans the prefilled paper example when #plan is clicked, and its legend has one
  entry per candidate with the length /v1/plan gives for the same body (two decimals), the
  optimal one marked, and each entry toggling its path;
- the canvas shows the four candidates' colours (the screenshot is the proof, saved for review);
- a route body draws one legend entry per leg;
- a wind plan shows each candidate's duration and draws every found one (over the ground), and a
  trip body draws its legs and names its order;
- a goal too close gives the 422 in #error (title, detail, pointer) and the drawing stays;
- broken JSON in the editor is reported in #error without a request;
- no console errors or page errors, and no request left the service's origin.

The browser is whatever CHROMIUM names (default: `chromium` on PATH); nothing is downloaded.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import urllib.request
from pathlib import Path
from typing import Any

from cases import FIGURE4, ROUTE, TRIP
from PIL import Image
from playwright.sync_api import ConsoleMessage, Page, Request, sync_playwright
from playwright.sync_api import TimeoutError as PlaywrightTimeout

COLOURS = {"CSC1": (0xD6, 0x27, 0x28), "CSC2": (0x1F, 0x77, 0xB4), "CSC3": (0x2C, 0xA0, 0x2C), "CSC4": (0x94, 0x67, 0xBD)}
# The paper's example in a wind of a third of the airspeed.
WIND_PLAN = dict(FIGURE4, wind=[5.0, 0.0, 0.0])


class Failed(Exception):
    pass


def check(condition: bool, what: str) -> None:
    if not condition:
        raise Failed(what)
    print(f"ok: {what.split(':')[0]}")


def post(base: str, path: str, body: Any) -> Any:
    request = urllib.request.Request(
        base + path, data=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )
    with urllib.request.urlopen(request, timeout=30) as response:
        return json.load(response)


def plan_and_wait(page: Page) -> None:
    page.wait_for_selector("#plan:not([disabled])")
    page.click("#plan")
    page.wait_for_selector("body[data-state=idle]")


def colour_pixels(path: Path) -> dict[str, int]:
    """How many pixels of the screenshot are close to each candidate's colour."""
    image = Image.open(path).convert("RGB")
    counts = dict.fromkeys(COLOURS, 0)
    # The canvas is right of the 360 px editor column.
    for r, g, b in image.crop((360, 0, image.width, image.height)).get_flattened_data():
        for name, (cr, cg, cb) in COLOURS.items():
            if abs(r - cr) + abs(g - cg) + abs(b - cb) < 90:
                counts[name] += 1
    return counts


def run(base: str, screenshot: Path) -> None:
    browser_path = shutil.which(os.environ.get("CHROMIUM", "chromium"))
    if browser_path is None:
        raise Failed("no Chromium: install Debian's chromium package or set CHROMIUM")
    console: list[str] = []
    outside: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=browser_path,
            # Software WebGL (SwiftShader): the CI machine has no GPU. --no-sandbox: CI runs as root.
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
        )
        page = browser.new_page(viewport={"width": 1280, "height": 760})

        def on_console(message: ConsoleMessage) -> None:
            if message.type == "error":
                console.append(message.text)

        def on_request(request: Request) -> None:
            if not (request.url.startswith(base + "/") or request.url.startswith("data:")):
                outside.append(request.url)

        page.on("console", on_console)
        page.on("pageerror", lambda e: console.append(f"page error: {e}"))
        page.on("request", on_request)
        # Anything for another origin is answered here, never fetched: the page must not need it.
        page.route(lambda url: not url.startswith(base + "/"), lambda route: route.abort())

        page.goto(base + "/viewer")
        plan_and_wait(page)
        body = json.loads(page.input_value("#request"))
        expected = post(base, "/v1/plan", body)
        for candidate in expected["candidates"]:
            entry = page.locator(f'#legend [data-candidate="{candidate["id"]}"]')
            check(entry.count() == 1, f"legend entry {candidate['id']}: {entry.count()} found")
            text = entry.inner_text()
            if candidate["found"]:
                want = f"{candidate['length']:.2f} m"
                check(want in text, f"{candidate['id']} length in the legend: want {want!r}, got {text!r}")
            else:
                check("no solution" in text, f"{candidate['id']} not found: want 'no solution', got {text!r}")
            optimal = "optimal" in (entry.get_attribute("class") or "").split()
            is_optimal = candidate["id"] == expected["optimal"]
            check(optimal == is_optimal, f"{candidate['id']} class optimal: {optimal}, /v1/plan optimal {expected['optimal']}")

        screenshot.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(screenshot))
        counts = colour_pixels(screenshot)
        check(all(n >= 200 for n in counts.values()), f"each candidate visible in the drawing: colour pixels {counts}")

        first = page.locator('#legend [data-candidate="CSC1"]')
        first.click()
        check("hidden" in (first.get_attribute("class") or ""), "clicking CSC1 hides it")
        hidden = colour_pixels_of_page(page, screenshot.with_name("viewer-hidden.png"))
        check(hidden["CSC1"] < counts["CSC1"] // 4, f"CSC1 hidden in the drawing: {counts['CSC1']} -> {hidden['CSC1']} pixels")
        first.click()
        check("hidden" not in (first.get_attribute("class") or ""), "clicking CSC1 again shows it")

        page.fill("#request", json.dumps(ROUTE))
        plan_and_wait(page)
        legs = page.locator("#legend [data-leg]")
        route = post(base, "/v1/route", ROUTE)
        check(legs.count() == len(route["legs"]), f"route legs in the legend: {legs.count()}, /v1/route {len(route['legs'])}")
        summary = page.inner_text("#summary")
        check(f"{route['length']:.2f} m" in summary, f"route length in the summary: {summary!r}")

        page.fill("#request", json.dumps(WIND_PLAN))
        plan_and_wait(page)
        wind = post(base, "/v1/plan", WIND_PLAN)
        for candidate in (c for c in wind["candidates"] if c["found"]):
            text = page.locator(f'#legend [data-candidate="{candidate["id"]}"]').inner_text()
            want = f"{candidate['duration']:.2f} s"
            check(want in text, f"{candidate['id']} duration in the wind legend: want {want!r}, got {text!r}")
        summary = page.inner_text("#summary")
        check("over the ground" in summary, f"a wind plan says what is drawn: {summary!r}")
        counts = colour_pixels_of_page(page, screenshot.with_name("viewer-wind.png"))
        found = [c["id"] for c in wind["candidates"] if c["found"]]
        check(all(counts[k] >= 200 for k in found), f"each wind candidate visible: colour pixels {counts}")

        page.fill("#request", json.dumps(TRIP))
        plan_and_wait(page)
        trip = post(base, "/v1/trip", TRIP)
        legs = page.locator("#legend [data-leg]")
        check(legs.count() == len(trip["legs"]), f"trip legs in the legend: {legs.count()}, /v1/trip {len(trip['legs'])}")
        summary = page.inner_text("#summary")
        order = " → ".join(str(i) for i in trip["order"])
        check(order in summary and f"{trip['length']:.2f} m" in summary, f"the trip's order and length in the summary: {summary!r}")

        page.fill("#request", json.dumps(body))
        plan_and_wait(page)
        before = len(console)
        close = dict(body, goal=dict(body["goal"], position=[10, 10, 10]))
        page.fill("#request", json.dumps(close))
        plan_and_wait(page)
        error = page.locator("#error")
        text = error.inner_text() if error.is_visible() else ""
        check("422" in text and "/goal/position" in text, f"a too-close goal shows the 422 with its pointer: {text!r}")
        check(page.locator("#legend [data-candidate]").count() == 4, "the last good drawing stays after the error")
        # Chromium logs the 422 itself as a failed resource load; that one is expected.
        console[before:] = [m for m in console[before:] if "status of 422" not in m]

        page.fill("#request", "{ not json")
        plan_and_wait_local(page)
        text = page.inner_text("#error")
        check("not valid JSON" in text, f"broken JSON is reported: {text!r}")
        browser.close()
    check(not console, f"no console errors: {console}")
    check(not outside, f"nothing fetched from outside the service: {outside}")


def plan_and_wait_local(page: Page) -> None:
    """Clicks plan for a body the page rejects before any request."""
    page.wait_for_selector("#plan:not([disabled])")
    page.click("#plan")
    page.wait_for_selector("#error.shown")


def colour_pixels_of_page(page: Page, path: Path) -> dict[str, int]:
    page.screenshot(path=str(path))
    counts = colour_pixels(path)
    path.unlink()
    return counts


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    base, screenshot = sys.argv[1].rstrip("/"), Path(sys.argv[2])
    try:
        run(base, screenshot)
    except Failed as failure:
        print(f"FAILED: {failure}")
        return 1
    except PlaywrightTimeout as timeout:
        print(f"FAILED: the page did not get there in time: {timeout}")
        return 1
    print(f"viewer: all checks passed; screenshot at {screenshot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
