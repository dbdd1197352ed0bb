"""`cdpr explore`: the JSON API against cdpr's own functions, the server (page, offline plotly.js,
errors as HTTP 400), the command's URL and binding, and the page in a real headless browser
(Debian's chromium driven by Playwright): the tensions shown equal cdpr.solve's after moving the
controls. The browser part skips, saying why, where chromium or Playwright is missing."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
import warnings

import numpy as np
import pytest

import cdpr

pytest.importorskip("starlette", reason="the explore extra (starlette, uvicorn, plotly) is not installed")
uvicorn = pytest.importorskip("uvicorn", reason="the explore extra is not installed")

from cdpr.explore import ApiError, Explorer  # noqa: E402
from cdpr.explore.server import make_app  # noqa: E402
from reference_geometry import anchor_points  # noqa: E402


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def _serving(robot: cdpr.Robot):
    """The explorer for ``robot`` on a free local port: its URL."""
    port = _free_port()
    srv = uvicorn.Server(uvicorn.Config(make_app(robot), host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not srv.started and time.monotonic() < deadline:
        time.sleep(0.05)
    assert srv.started
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        srv.should_exit = True
        thread.join(10)


@pytest.fixture(scope="module")
def server():
    with _serving(cdpr.load_robot("rowc")) as url:
        yield url


def _post(url: str, body: bytes) -> tuple[int, dict]:
    req = urllib.request.Request(url, data=body, headers={"Content-Type": "application/json"}, method="POST")
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5", "spatial7", "spatial9"])
def test_api_answers_what_cdpr_computes(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        robot = cdpr.load_robot(name)
    ex = Explorer(robot)
    info = ex.info()
    assert info["coordinates"] == cdpr.patterns.coordinate_names(robot.motion_pattern)
    w = np.zeros(robot.dof)
    w[0] = 3.0
    d = ex.solve({"pose": list(robot.home_pose), "wrench": list(w), "method": "sotda", "nu": 0.4})
    small = w  # a non-zero wrench is SOTDA's dw_e
    sol = cdpr.solve(robot, robot.home_pose, w, "sotda", nu=0.4, small_wrench=small)
    np.testing.assert_allclose(d["tensions"], sol.tensions, rtol=1e-9)
    assert d["status"] == sol.status
    np.testing.assert_allclose(d["lengths"], robot.cable_lengths(robot.home_pose), rtol=1e-9)
    if robot.redundancy == 2:
        fs = cdpr.feasible_set(robot, robot.home_pose, w)
        np.testing.assert_allclose(d["polygon"]["vertices"], fs.vertices, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(d["polygon"]["is"], sol.sotda.point_is, rtol=1e-9, atol=1e-9)
        for which in ("so", "is", "bary"):  # in metres, as the API's SotdaResult has them
            assert d["polygon"][f"directional_displacement_{which}"] == pytest.approx(
                getattr(sol.sotda, f"directional_displacement_{which}"), rel=1e-12)
    else:
        assert d["polygon"] is None
    # without pulleys: each cable straight from its exit point to its anchor point, no pulley
    assert d["pulleys"] is None
    np.testing.assert_allclose(d["cable_paths"], np.stack([robot.exit_points, d["anchors"]], axis=1), atol=1e-12)
    json.dumps(d, allow_nan=False)  # strict JSON: no NaN


def _pulley_robots() -> dict[str, cdpr.Robot]:
    rowc = cdpr.load_robot("rowc")
    return {"rowc_pulleys": cdpr.load_robot("rowc_pulleys"),
            "three_of_eight": rowc.replace(pulley_radius=[0.03] * 3 + [0.0] * 5, pulley_axis=[0, 0, 1])}


@pytest.mark.parametrize("kind", ["rowc_pulleys", "three_of_eight"])
def test_api_sends_the_cables_paths_over_the_pulleys(kind):
    """Each cable's path from its exit point, over its pulley's arc, to the tangent point and the
    anchor point (a point exit's: its two ends), and each pulley's circle through its exit and
    tangent points, at the pose asked for."""
    robot = _pulley_robots()[kind]
    pose = [1.2, 0.3, 0.7, 0.05, -0.04, 0.1]
    d = Explorer(robot).solve({"pose": pose, "map": False})
    T, B, r = robot.tangent_points(pose), anchor_points(robot, pose), robot.pulley_radius
    assert len(d["cable_paths"]) == robot.n_cables
    for i, path in enumerate(np.array(line, dtype=float) for line in d["cable_paths"]):
        np.testing.assert_allclose(path[0], robot.exit_points[i], atol=1e-9)
        np.testing.assert_allclose(path[-1], B[i], atol=1e-9)
        np.testing.assert_allclose(path[-2], T[i], atol=1e-9)
        assert len(path) == (13 if r[i] > 0 else 2)  # the arc's 12 points and B_i, or A_i and B_i
    over = np.flatnonzero(r > 0)
    assert [q["cable"] for q in d["pulleys"]] == list(over + 1)
    for q in d["pulleys"]:
        i, circle = q["cable"] - 1, np.array(q["circle"], dtype=float)
        assert q["radius"] == r[i]
        np.testing.assert_allclose(circle[0], circle[-1], atol=1e-12)  # closed
        e, u = robot.pulley_axis[i], B[i] - robot.exit_points[i]
        n = (u - (u @ e) * e) / np.linalg.norm(u - (u @ e) * e)  # across the axis, towards B_i
        centre = robot.exit_points[i] + r[i] * n
        np.testing.assert_allclose(circle[:-1].mean(axis=0), centre, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(circle - centre, axis=1), r[i], rtol=1e-6)
        assert np.linalg.norm(T[i] - centre) == pytest.approx(r[i], rel=1e-6)
        assert np.linalg.norm(circle - robot.exit_points[i], axis=1).min() < 1e-9
        np.testing.assert_allclose(np.mean(q["axis"], axis=0), robot.exit_points[i], atol=1e-9)
    json.dumps(d, allow_nan=False)


def test_api_limits_and_methods(rowc):
    ex = Explorer(rowc)
    d = ex.solve({"t_min": 20.0, "t_max": 150.0, "method": "qp"})
    robot = rowc.replace(t_min=np.full(8, 20.0), t_max=np.full(8, 150.0))
    np.testing.assert_allclose(d["tensions"], cdpr.solve(robot, rowc.home_pose, np.zeros(6), "qp").tensions, rtol=1e-9)
    assert ex.solve({"t_max": 15.0})["status"] == "infeasible"


@pytest.mark.parametrize("body, message", [
    ({"pose": [1, 2]}, "pose: expected 6 numbers"),
    ({"pose": [1, 2, 3, float("nan"), 0, 0]}, "pose: every value must be finite"),
    ({"wrench": "x"}, "wrench: expected 6 numbers"),
    ({"method": "magic"}, "method: unknown 'magic'"),
    ({"nu": 1.5}, r"nu: expected a number in \[0, 1\]"),
    ({"t_min": 50, "t_max": 20}, "t_min exceeds t_max"),
    ({"speed": 1}, "request: unknown key"),
])
def test_api_bad_input_is_named(rowc, body, message):
    with pytest.raises(ApiError, match=message):
        Explorer(rowc).solve(body)


def test_server_page_script_and_errors(server):
    with urllib.request.urlopen(server + "/", timeout=30) as r:
        page = r.read().decode()
    assert "/static/plotly.min.js" in page and "http" not in page.replace("http-equiv", "")  # nothing from a CDN
    with urllib.request.urlopen(server + "/static/plotly.min.js", timeout=30) as r:
        assert len(r.read()) > 1_000_000
    with urllib.request.urlopen(server + "/api/robot", timeout=30) as r:
        assert json.loads(r.read())["name"] == "rowc"
    status, body = _post(server + "/api/solve", b'{"pose": [1, 2]}')
    assert status == 400 and "pose: expected 6 numbers" in body["error"]
    status, body = _post(server + "/api/solve", b"not json")
    assert status == 400 and "not valid JSON" in body["error"]
    status, body = _post(server + "/api/solve", b'{"nu": 0.5}')
    assert status == 200 and body["status"] == "ok"
    with pytest.raises(urllib.error.HTTPError):
        urllib.request.urlopen(server + "/static/../../secret", timeout=30)
    for icon in ("/favicon.ico", "/static/favicon.svg"):  # (browsers ask for /favicon.ico whatever the page says)
        with urllib.request.urlopen(server + icon, timeout=30) as r:
            assert r.headers["content-type"].startswith("image/svg+xml") and b"<svg" in r.read()


def test_the_command_prints_its_url_and_binds_to_this_machine():
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "cdpr", "explore", "planar5", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        deadline = time.monotonic() + 60
        while "cdpr explore:" not in line and time.monotonic() < deadline:
            line = proc.stdout.readline()
        assert f"http://127.0.0.1:{port}/" in line
        for _ in range(100):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/robot", timeout=5) as r:
                    assert json.loads(r.read())["name"] == "planar5"
                break
            except urllib.error.URLError:
                time.sleep(0.1)
        else:
            pytest.fail("the server did not answer")
        from cdpr.cli import build_parser

        assert build_parser().parse_args(["explore"]).host == "127.0.0.1"  # this machine only, unless asked
    finally:
        proc.terminate()
        proc.wait(10)


def _chromium() -> str | None:
    return os.environ.get("CDPR_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")


@contextlib.contextmanager
def _page(url: str):
    """A headless chromium page on ``url``, loaded and drawn once; its console's messages and the
    failed requests (HTTP 400 and above) gathered in ``page.problems``."""
    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (the test extra)")
    browser_path = _chromium()
    if browser_path is None:
        pytest.skip("no chromium on this machine (Debian: apt install chromium; .ci/run installs it)")
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=browser_path, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.console_texts, page.failed = [], []
        page.on("console", lambda m: page.console_texts.append(f"{m.type}: {m.text}"))
        page.on("response", lambda r: page.failed.append(f"HTTP {r.status} {r.url}") if r.status >= 400 else None)
        page.goto(url + "/")
        page.wait_for_function("window.cdprTimings.length >= 1", timeout=60_000)
        try:
            yield page
        finally:
            browser.close()


def _change(page, selector: str, value: float | str) -> None:
    """Types ``value`` into a field and waits until the page has drawn the answer, idle."""
    count = page.evaluate("window.cdprTimings.length")
    page.fill(selector, str(value))
    page.dispatch_event(selector, "change")
    page.wait_for_function(f"window.cdprTimings.length > {count} && !window.cdprBusy()", timeout=60_000)


def _own_messages(page) -> list[str]:
    """What the page, plotly or the server put in the console or refused: errors, plotly's
    warnings ("WARN: ..."), failed requests (the browser's own GL notices left out)."""
    return [m for m in page.console_texts if m.startswith("error") or "WARN" in m] + page.failed


def test_the_page_in_a_browser(server, tmp_path, record_property):
    rowc = cdpr.load_robot("rowc")
    with _page(server) as page:
        def move(selector: str, value: float, count: int) -> None:
            page.fill(selector, str(value))
            page.dispatch_event(selector, "change")
            page.wait_for_function(f"window.cdprTimings.length >= {count}", timeout=60_000)

        count = 1
        for nu in (0.2, 0.5, 0.9):
            count += 1
            move("#nu-value", nu, count)
        for x in (1.3, 1.6):
            count += 1
            move("#pose-0-value", x, count)
        count += 1
        move("#wrench-1-value", 12.5, count)
        # idle, with the final state drawn (a change can queue one more request), read at once
        page.wait_for_function("!window.cdprBusy() && window.cdprLastRequest.wrench[1] === 12.5 && "
                               "window.cdprLastRequest.pose[0] === 1.6 && window.cdprLastRequest.nu === 0.9",
                               timeout=60_000)
        shown = np.array(page.evaluate("Array.from({length: 8}, (_, i) => "
                                       "parseFloat(document.getElementById(`tension-${i + 1}`).dataset.value))"))
        pose = rowc.home_pose.copy()
        pose[0] = 1.6
        w = np.array([0, 12.5, 0, 0, 0, 0.0])
        expected = cdpr.solve(rowc, pose, w, "sotda", nu=0.9, small_wrench=w).tensions
        np.testing.assert_allclose(shown, expected, rtol=1e-9)
        assert page.text_content("#status") == "ok"
        page.screenshot(path=str(tmp_path / "explore.png"))
        assert (tmp_path / "explore.png").stat().st_size > 20_000
        timings = page.evaluate("window.cdprTimings")[1:]  # (the first includes loading plotly)
        record_property("update_ms", timings)
        print(f"\nexplore: change-to-redrawn times {', '.join(f'{t:.0f}' for t in timings)} ms")
        # the cables' legend line in the cables' colour (a line coloured by numbers has none: black)
        legend = page.evaluate("Array.from(document.querySelectorAll('#robot-view .legend .traces'), t => "
                               "[t.textContent, getComputedStyle(t.querySelector('path')).stroke])")
        assert legend[0][0] == "cables" and legend[0][1] not in ("rgb(0, 0, 0)", "none", "")
        lines = _drawn_lines(page)  # no pulleys: each cable one straight segment, from A_i to B_i
        assert "pulleys" not in lines and [len(c) for c in lines["cables"]] == [2] * 8
        np.testing.assert_allclose([c[0] for c in lines["cables"]], rowc.exit_points, atol=1e-9)
        np.testing.assert_allclose([c[1] for c in lines["cables"]], anchor_points(rowc, pose), atol=1e-9)
        assert _own_messages(page) == []  # no favicon 404, no plotly colour warning
        page.fill("#t_min-all", "300")  # bad limits from the page: the API's error shown, nothing else changes
        page.dispatch_event("#t_min-all", "change")
        page.wait_for_function("document.getElementById('status').textContent === 'error'", timeout=60_000)
        assert "t_min exceeds t_max" in page.text_content("#message")


def _drawn_lines(page) -> dict[str, list[np.ndarray]]:
    """The 3-D view's line traces as plotly holds them: by trace name, each polyline (the
    points between nulls) as an array (k, 3)."""
    traces = page.evaluate("Array.from(document.getElementById('robot-view').data, t => [t.name, t.mode, t.x, t.y, t.z])")
    out: dict[str, list[np.ndarray]] = {}
    for name, mode, x, y, z in traces:
        if mode != "lines":
            continue
        lines, points = out.setdefault(name, []), []
        for q in zip(x, y, z):
            if q[0] is None:
                lines.append(np.array(points, dtype=float)) if points else None
                points = []
            else:
                points.append(q)
        if points:
            lines.append(np.array(points, dtype=float))
    return out


def test_the_page_draws_the_cables_over_their_pulleys():
    """rowc_pulleys: the 3-D view draws each cable along its path (its last two points the
    tangent point and the anchor point), each pulley's circle and its swivel axis, with a legend
    entry for the pulleys."""
    robot = cdpr.load_robot("rowc_pulleys")
    with _serving(robot) as url, _page(url) as page:
        lines = _drawn_lines(page)
        cables = lines["cables"]  # (the first "cables" trace; its legend twin has no points)
        assert len(cables) == robot.n_cables
        T, B = robot.tangent_points(robot.home_pose), anchor_points(robot, robot.home_pose)
        for i, path in enumerate(cables):
            assert len(path) == 13
            np.testing.assert_allclose(path[0], robot.exit_points[i], atol=1e-9)
            np.testing.assert_allclose(path[-2], T[i], atol=1e-9)
            np.testing.assert_allclose(path[-1], B[i], atol=1e-9)
        assert len(lines["pulleys"]) == len(lines["swivel axes"]) == robot.n_cables
        for i, circle in enumerate(lines["pulleys"]):
            assert np.linalg.norm(circle - robot.exit_points[i], axis=1).min() < 1e-9
            assert np.ptp(circle, axis=0).max() == pytest.approx(2 * robot.pulley_radius[i], rel=1e-3)
        legend = page.evaluate("Array.from(document.querySelectorAll('#robot-view .legend .traces'), t => t.textContent)")
        assert "pulleys" in legend and "swivel axes" in legend
        assert _own_messages(page) == []


def _svg_box(page, selector: str) -> dict:
    return page.evaluate(f"(() => {{ const b = document.querySelector('{selector}').getBoundingClientRect(); "
                         "return {x0: b.left, x1: b.right, y0: b.top, y1: b.bottom}; })()")


def test_the_page_keeps_each_cables_limits_and_says_what_is_wrong(rowc):
    """Per-cable limits shown and sent as they are; a solution beyond the robot's own limits is
    not "ok"; tensions below 0 or above t_max inside the bars' axes; a value outside a slider's
    range and a platform outside the frame said so."""
    robot = rowc.replace(t_max=[60] + [200] * 7)
    with _serving(robot) as url, _page(url) as page:
        assert page.input_value("#t_max-0-value") == "60" and page.input_value("#t_max-1-value") == "200"
        assert page.text_content("#status") == "ok"
        shown = page.evaluate("window.cdprLast.tensions")
        np.testing.assert_allclose(shown, cdpr.solve(robot, robot.home_pose, np.zeros(6), "sotda", nu=0.0,
                                                     small_wrench=[0, 1, 0, 0, 0, 0]).tensions, rtol=1e-9)
        assert shown[0] <= 60 + 1e-9
        _change(page, "#t_max-all", 200)  # every cable up to 200 N: cable 1 leaves its own 60 N
        assert page.text_content("#status") == "beyond the robot's limits"
        assert "cable 1 at" in page.text_content("#message") and "t_max of 60 N" in page.text_content("#message")
        assert page.evaluate("window.cdprLast.tensions[0]") > 60
        _change(page, "#pose-0-value", 3.4)  # beyond the frame (x from 0 to 3 m): infeasible, tensions below 0
        assert "outside the slider's range (0 to 3)" in page.text_content("#pose-0-note")
        assert "outside the frame" in page.text_content("#notes") and "x = 3.4 m" in page.text_content("#notes")
        tensions = page.evaluate("window.cdprLast.tensions")
        assert min(tensions) < 0
        frame = _svg_box(page, "#tension-view .frame")
        bars = page.evaluate("Array.from(document.querySelectorAll('#tension-bars rect'), r => { "
                             "const b = r.getBoundingClientRect(); return [b.left, b.right, b.top, b.bottom, "
                             "parseFloat(r.dataset.value), b.height]; })")
        assert len(bars) == 8
        for x0, x1, y0, y1, value, height in bars:
            assert frame["x0"] <= x0 and x1 <= frame["x1"] and frame["y0"] <= y0 and y1 <= frame["y1"]
            assert height > 0 or abs(value) < 1e-6  # every bar drawn, the negative ones too
        assert _own_messages(page) == []


def _pixel(image, x: float, y: float) -> tuple[int, int, int]:
    return image.getpixel((int(round(x)), int(round(y))))[:3]


def test_the_map_stays_inside_the_polygon_and_captions_tell_values_apart():
    """planar5: the d^T dp map coloured just inside every edge of the polygon and not just outside
    (no cells sticking out); the caption's SO, IS and barycenter values, which differ in their
    fourth significant digit, printed apart."""
    from PIL import Image

    robot = cdpr.load_robot("planar5")
    with _serving(robot) as url, _page(url) as page:
        _change(page, "#nu-value", 0.5)
        outline = page.evaluate("Array.from(document.querySelector('#polygon-view .outline').points, p => [p.x, p.y])")
        svg = _svg_box(page, "#polygon-view")
        picture = Image.open(io.BytesIO(page.locator("#polygon-view").screenshot()))
        scale = picture.width / (svg["x1"] - svg["x0"])
        ring = np.array(outline) * scale  # (the SVG's viewBox is its size in CSS pixels)
        centre = ring.mean(axis=0)
        for a, b in zip(ring, np.roll(ring, -1, axis=0)):
            if np.linalg.norm(b - a) < 12 * scale:
                continue  # an edge too short to sample beside its vertices' markers
            mid = (a + b) / 2
            normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
            normal *= np.sign(np.dot(normal, mid - centre))  # outwards
            inside, outside = _pixel(picture, *(mid - 4 * scale * normal)), _pixel(picture, *(mid + 4 * scale * normal))
            assert min(outside) > 200, f"map colour {outside} outside the edge {a.round()} - {b.round()}"
            assert min(inside) < 200, f"no map colour {inside} inside the edge {a.round()} - {b.round()}"
        p = page.evaluate("window.cdprLast.polygon")
        values = [p[f"directional_displacement_{k}"] * 1e3 for k in ("so", "is", "bary")]  # (m: the page shows mm)
        assert len({f"{v:.3f}" for v in values}) == 1  # what three decimals would show
        text = page.text_content("#polygon-caption")
        shown = [float(v) for v in re.findall(r"(\d+\.\d+) mm", text)]
        assert len(shown) == 3 and len(set(shown)) == 3
        np.testing.assert_allclose(shown, values, rtol=1e-3)
        # the pointer's readout over the polygon's middle: the map's node there (sent in m), in mm
        middle = np.array(outline).mean(axis=0)
        page.mouse.move(svg["x0"] + middle[0], svg["y0"] + middle[1])
        read = re.fullmatch(r"λ = \((\S+), (\S+)\) N: dᵀdp (\S+) mm", page.text_content("#polygon-readout"))
        assert read is not None
        lam1, lam2, value = map(float, read.groups())
        grid = p["map"]
        i, j = np.abs(np.array(grid["lam1"]) - lam1).argmin(), np.abs(np.array(grid["lam2"]) - lam2).argmin()
        assert value == pytest.approx(grid["directional_displacement"][j][i] * 1e3, rel=1e-5)
        assert _own_messages(page) == []


@pytest.mark.parametrize("name", ["planar5", "point5", "spatial7", "spatial9"])
def test_api_default_small_wrench_without_a_wrench(name):
    """With no external wrench, SOTDA's dw_e is 1 N along the pattern's lateral axis (x for the
    planar patterns, y otherwise), on every kind of robot."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        robot = cdpr.load_robot(name)
    d = Explorer(robot).solve({"nu": 1.0})
    axis = cdpr.patterns.default_direction(robot.motion_pattern)
    small = cdpr.patterns.pattern_wrench(robot.motion_pattern, np.r_[axis, 0, 0, 0])
    sol = cdpr.solve(robot, robot.home_pose, np.zeros(robot.dof), "sotda", nu=1.0, small_wrench=small)
    np.testing.assert_allclose(d["tensions"], sol.tensions, rtol=1e-9)
    assert len(d["platform"]) == robot.n_cables + 1  # the anchors' closed loop (point masses: all at P)


def test_api_keeps_the_robots_own_limits(rowc):
    """Per-cable limits reach the solver as they are; a solution within the page's wider limits
    but beyond the robot's own is "beyond_robot_limits", naming the cable, never "ok"."""
    robot = rowc.replace(t_max=[60] + [200] * 7)
    ex = Explorer(robot)
    d = ex.solve({"wrench": [0, 12.5, 0, 0, 0, 0]})
    expected = cdpr.solve(robot, robot.home_pose, [0, 12.5, 0, 0, 0, 0], "sotda", nu=0.0,
                          small_wrench=[0, 12.5, 0, 0, 0, 0])
    np.testing.assert_allclose(d["tensions"], expected.tensions, rtol=1e-9)
    assert d["status"] == "ok" and d["tensions"][0] <= 60 + 1e-9 and d["beyond_robot_limits"] == []
    assert d["robot_t_max"] == [60.0] + [200.0] * 7
    d = ex.solve({"wrench": [0, 12.5, 0, 0, 0, 0], "t_max": 200})
    wide = cdpr.solve(rowc, rowc.home_pose, [0, 12.5, 0, 0, 0, 0], "sotda", nu=0.0, small_wrench=[0, 12.5, 0, 0, 0, 0])
    np.testing.assert_allclose(d["tensions"], wide.tensions, rtol=1e-9)
    assert wide.status == "ok" and wide.tensions[0] > 60  # the case: ok for the page's limits only
    assert d["status"] == "beyond_robot_limits" and d["solver_status"] == "ok"
    assert [b["cable"] for b in d["beyond_robot_limits"]] == [1]
    assert "cable 1 at" in d["message"] and "t_max of 60 N" in d["message"]
    d = ex.solve({"t_max": 200, "t_min": 0})  # wider on both sides, but the tensions stay inside: ok
    assert d["status"] == ("ok" if min(d["tensions"]) >= 10 and d["tensions"][0] <= 60 else "beyond_robot_limits")


@pytest.mark.parametrize("name, pose, what", [
    ("rowc", [3.4, 0.35, 0.59, 0, 0, 0], "the platform's point P is at x = 3.4 m"),
    ("rowc", [1.5, 0.35, 1.48, 0, 0, 0], "attachment point"),   # P inside, the platform's top above the frame
    ("planar5", [1.0, -0.2, 0.0], "z = -0.2 m"),
    ("point5", [1.0, 1.0, 2.5], "z = 2.5 m"),
])
def test_api_says_outside_the_frame(name, pose, what):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        robot = cdpr.load_robot(name)
    ex = Explorer(robot)
    assert ex.solve({"map": False})["outside_frame"] is None  # at home: inside
    note = ex.solve({"pose": pose, "map": False})["outside_frame"]
    assert note is not None and note.startswith("outside the frame") and what in note


def test_api_map_as_computed(rowc):
    """The map's values as displacement_map gives them (not rounded: planar5's differ in their
    sixth significant digit), and a filled copy reaching past the polygon's edges."""
    from cdpr.plots import displacement_map

    robot = cdpr.load_robot("planar5")
    d = Explorer(robot).solve({"wrench": [5, 0, 0]})
    _, _, v = displacement_map(robot, robot.home_pose, [5, 0, 0], grid=len(d["polygon"]["map"]["lam1"]),
                               direction=[1, 0, 0])
    shown = np.array(d["polygon"]["map"]["directional_displacement"], dtype=float)
    np.testing.assert_allclose(shown[np.isfinite(v)], v[np.isfinite(v)], rtol=1e-12)  # both in metres
    assert np.array_equal(np.isnan(shown), np.isnan(v))
    filled = np.array(d["polygon"]["map"]["directional_displacement_filled"], dtype=float)
    assert np.isfinite(filled).sum() > np.isfinite(v).sum()
    np.testing.assert_array_equal(filled[np.isfinite(v)], shown[np.isfinite(v)])


def test_api_without_the_map_still_gives_the_polygon(rowc):
    """What the page asks when only nu or the method change (map: false): the polygon and its
    points, for the nu asked, without the map it already has."""
    ex = Explorer(rowc)
    w = [0, 12.5, 0, 0, 0, 0]
    d = ex.solve({"wrench": w, "nu": 0.7, "map": False})
    sol = cdpr.solve(rowc, rowc.home_pose, w, "sotda", nu=0.7, small_wrench=w)
    np.testing.assert_allclose(d["polygon"]["vertices"], cdpr.feasible_set(rowc, rowc.home_pose, w).vertices, atol=1e-9)
    np.testing.assert_allclose(d["polygon"]["is"], sol.sotda.point_is, atol=1e-9)
    assert d["polygon"]["map"] is None and ex.solve({"wrench": w})["polygon"]["map"] is not None
