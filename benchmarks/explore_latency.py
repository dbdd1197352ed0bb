"""The explorer's update time: from a change of a control to its redrawn views, measured in a
headless chromium (Playwright) against a local server, for changes of nu (tensions and points
only: the d^T dp map is reused) and of the pose (everything, the map included). Prints the
median and 90th percentile (figures, not assertions).

    python benchmarks/explore_latency.py [--robot rowc] [--changes 20] [--chromium PATH]
"""

from __future__ import annotations

import argparse
import shutil
import socket
import threading
import time

import numpy as np
import uvicorn
from playwright.sync_api import sync_playwright

import cdpr
from cdpr.explore.server import make_app


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--robot", default="rowc")
    parser.add_argument("--changes", type=int, default=20)
    parser.add_argument("--chromium", default=shutil.which("chromium") or shutil.which("chromium-browser"))
    args = parser.parse_args()
    robot = cdpr.load_robot(args.robot)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(make_app(robot), host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.05)
    results = {}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=args.chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.goto(f"http://127.0.0.1:{port}/")
        page.wait_for_function("window.cdprTimings.length >= 1", timeout=60_000)
        count = 1
        lo, hi = robot.home_pose[0] - 0.2, robot.home_pose[0] + 0.2
        for kind, selector, values in (("nu", "#nu-value", np.linspace(0.05, 0.95, args.changes)),
                                       ("pose x", "#pose-0-value", np.linspace(lo, hi, args.changes))):
            start = count
            for v in values:
                count += 1
                page.fill(selector, f"{v:.4f}")
                page.dispatch_event(selector, "change")
                page.wait_for_function(f"window.cdprTimings.length >= {count}", timeout=60_000)
            results[kind] = np.array(page.evaluate("window.cdprTimings")[start:count])
        browser.close()
    server.should_exit = True
    thread.join(10)  # (a server left running at exit holds core objects, which nanobind reports)
    for kind, t in results.items():
        print(f"{robot.name}, change of {kind}: median {np.median(t):.0f} ms, 90th percentile "
              f"{np.percentile(t, 90):.0f} ms over {t.size} changes")


if __name__ == "__main__":
    main()
