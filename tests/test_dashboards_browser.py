"""The real thing: ``exeplan dashboard`` on a free localhost port, the Planner page in headless Chromium.

Uses Debian's ``/usr/bin/chromium`` driven by Playwright (no downloaded browser); skipped where either
is missing. A screenshot of the planned instruction goes to ``test-artifacts/`` (git-ignored).
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).resolve().parent.parent / "test-artifacts"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]

pytest.importorskip("playwright.sync_api")
pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's /usr/bin/chromium")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_healthy(url: str, proc: subprocess.Popen[bytes], timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"the dashboard exited with {proc.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.read().strip() == b"ok":
                    return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError(f"{url} did not answer within {timeout:.0f} s")


@pytest.fixture
def dashboard(small_workspace: Path, tmp_path: Path) -> Iterator[str]:
    """``exeplan dashboard`` on a copy of the small workspace; yields its base URL."""
    ws = tmp_path / "ws"
    shutil.copytree(small_workspace, ws)  # the planner writes its parse cache into the workspace
    port = free_port()
    log = (tmp_path / "dashboard.log").open("wb")
    # A session of its own, so that the CLI and the Streamlit server it starts stop together.
    proc = subprocess.Popen([sys.executable, "-m", "exeplan.cli", "dashboard", "--workspace", str(ws),
                             "--port", str(port)], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        wait_healthy(f"http://127.0.0.1:{port}/_stcore/health", proc)
        yield f"http://127.0.0.1:{port}"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        log.close()


def test_planner_page_in_a_real_browser(dashboard: str) -> None:
    from playwright.sync_api import expect, sync_playwright

    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1800})
            page.goto(f"{dashboard}/planner", wait_until="domcontentloaded")
            box = page.get_by_role("textbox", name="Instruction")
            expect(box).to_be_visible(timeout=30_000)
            box.fill("Install a screw at the bottom right spot.")
            box.press("Control+Enter")  # Streamlit's text area commits on Ctrl+Enter
            expect(page.get_by_text("Step 1: DrillHole")).to_be_visible(timeout=30_000)
            expect(page.get_by_text("Step 2: InstallScrew")).to_be_visible()
            expect(page.get_by_text("The plan is executable.")).to_be_visible()
            expect(page.get_by_test_id("stMetricValue").first).to_have_text(re.compile(r"^[01]\.\d\d$"))
            page.wait_for_timeout(1500)  # the tables are drawn on canvases after the data arrives
            page.screenshot(path=str(ARTIFACTS / "dashboard_planner.png"), full_page=True)
        finally:
            browser.close()
