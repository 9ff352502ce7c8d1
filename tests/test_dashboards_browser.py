"""The real thing: ``exeplan dashboard`` on a free localhost port, its pages in headless Chromium.

Uses Debian's ``/usr/bin/chromium`` driven by Playwright (no downloaded browser); skipped where either
is missing. The screenshots are the readability test's artefacts, in ``test-artifacts/`` (git-ignored):
``dashboard_planner.png`` (a planned instruction) and ``dashboard_<page>[_<tab>].png``, every page and
every tab of it, full length.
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
from typing import Any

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


def wait_idle(page: Any, timeout_s: float = 120.0) -> None:
    """Until the script run is over (the app's ``data-test-script-state``, as Streamlit's own end-to-end
    tests read it) and no spinner is left, then the charts' drawing."""
    deadline = time.monotonic() + timeout_s
    page.wait_for_timeout(500)
    app = page.get_by_test_id("stApp")
    while (app.get_attribute("data-test-script-state") in ("running", "initial")
           or page.get_by_test_id("stSpinner").count()):
        if time.monotonic() > deadline:
            raise TimeoutError(f"{page.url} still running after {timeout_s:.0f} s")
        page.wait_for_timeout(300)
    page.wait_for_timeout(1500)  # the tables and charts are drawn on canvases after the data arrives


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")


def test_every_page_and_tab_screenshot_without_errors(dashboard: str) -> None:
    from playwright.sync_api import expect, sync_playwright

    from exeplan.dashboards.app import PAGES

    ARTIFACTS.mkdir(exist_ok=True)
    shots: list[Path] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            # Narrower than a laptop screen (what must scroll rather than squeeze does so here), and tall:
            # Streamlit scrolls its main block inside the page, so a screenshot shows one viewport.
            page = browser.new_page(viewport={"width": 1200, "height": 2400})
            for script, title, _ in PAGES:
                stem = Path(script).stem
                page.goto(f"{dashboard}/{'' if stem == 'overview' else stem}", wait_until="domcontentloaded")
                expect(page.get_by_test_id("stHeading").first).to_be_visible(timeout=60_000)
                wait_idle(page)
                tabs = page.get_by_role("tab")
                names = [tabs.nth(k).inner_text() for k in range(tabs.count())] or [""]
                for k, name in enumerate(names):
                    if k:
                        tabs.nth(k).click()
                        wait_idle(page)
                    assert page.get_by_test_id("stException").count() == 0, f"{title} / {name}: an exception"
                    shot = ARTIFACTS / f"dashboard_{stem}{'_' + _slug(name) if k else ''}.png"
                    page.screenshot(path=str(shot), full_page=True)
                    shots.append(shot)
                if stem == "annotation":  # the dependency tree keeps its size and scrolls inside its box
                    page.get_by_role("tab").first.click()
                    wait_idle(page)
                    box = page.locator(".st-key-label-tree")
                    scroll, client, overflow = box.evaluate(
                        "e => [e.scrollWidth, e.clientWidth, getComputedStyle(e).overflowX]")
                    natural, drawn = box.locator("img").evaluate("e => [e.naturalWidth, e.clientWidth]")
                    assert drawn == natural and overflow == "auto"
                    assert scroll > client or natural <= client  # wider than the page: it scrolls
        finally:
            browser.close()
    assert len(shots) >= 2 * len(PAGES)  # the pages and their tabs
    assert all(s.stat().st_size > 10_000 for s in shots)  # a drawn page, not a blank one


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
