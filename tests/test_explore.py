"""`cdpr explore`: the JSON API against cdpr's own functions, the server (page, offline plotly.js,
errors as HTTP 400), the command's URL and binding, and the page in a real headless browser
(Debian's chromium driven by Playwright): the tensions shown equal cdpr.solve's after moving the
controls. The browser part skips, saying why, where chromium or Playwright is missing."""

from __future__ import annotations

import json
import os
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


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    port = _free_port()
    srv = uvicorn.Server(uvicorn.Config(make_app(cdpr.load_robot("rowc")), host="127.0.0.1", port=port,
                                        log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not srv.started and time.monotonic() < deadline:
        time.sleep(0.05)
    assert srv.started
    yield f"http://127.0.0.1:{port}"
    srv.should_exit = True
    thread.join(10)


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
        np.testing.assert_allclose(d["polygon"]["is"], sol.point_is, rtol=1e-9, atol=1e-9)
    else:
        assert d["polygon"] is None
    json.dumps(d, allow_nan=False)  # strict JSON: no NaN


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


def test_the_page_in_a_browser(server, tmp_path, record_property):
    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed (the test extra)")
    browser_path = _chromium()
    if browser_path is None:
        pytest.skip("no chromium on this machine (Debian: apt install chromium; .ci/run installs it)")
    rowc = cdpr.load_robot("rowc")
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=browser_path, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(server + "/")
        page.wait_for_function("window.cdprTimings.length >= 1", timeout=60_000)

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
        count += 1  # bad limits from the page: the API's error shown, nothing else changes
        page.fill("#t_min-value", "300")
        page.dispatch_event("#t_min-value", "change")
        page.wait_for_function("document.getElementById('status').textContent === 'error'", timeout=60_000)
        assert "t_min exceeds t_max" in page.text_content("#message")
        browser.close()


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
