"""A real headless browser for the tests: Debian's chromium driven by
playwright (never a downloaded browser). tests/conftest.py registers this
module as a plugin, so every test module can ask for the fixture:

    def test_page(chromium: BrowserContext) -> None:
        page = chromium.new_page()

Do not import `chromium` into a test module: that defines a second fixture,
and a second sync playwright in the same thread fails ("Sync API inside the
asyncio loop") once the first is running.

`chromium` is one browser context per test module with a fresh temporary profile;
each test opens (and closes) its own pages. Missing chromium or playwright is
a failure naming what to install, never a skip.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from playwright.sync_api import BrowserContext, Page

CHROMIUM = "/usr/bin/chromium"
# Headless with a software GPU (SwiftShader) for WebGL, and nothing that calls
# home: no network services, component updates or sync.
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
TIMEOUT_MS = 10_000


def launch(playwright: Any, profile: str) -> BrowserContext:
    """Debian's chromium with its own profile folder (also for bench/viewer.py)."""
    if not os.access(CHROMIUM, os.X_OK):
        pytest.fail(
            f"{CHROMIUM} is missing: the browser tests need Debian's chromium "
            "(apt-get install chromium; scripts/setup.sh installs it)",
            pytrace=False,
        )
    context: BrowserContext = playwright.chromium.launch_persistent_context(
        profile,
        executable_path=CHROMIUM,
        args=CHROMIUM_ARGS,
        headless=True,
        accept_downloads=True,
        viewport={"width": 1280, "height": 800},
    )
    context.set_default_timeout(TIMEOUT_MS)
    return context


# Module scope: while a sync playwright runs, its event loop is the thread's
# running loop, and pytest-asyncio cannot run the async tests of a later module.
@pytest.fixture(scope="module")
def chromium(tmp_path_factory: pytest.TempPathFactory) -> Iterator[BrowserContext]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail(
            "playwright is not installed: pip install -e '.[test]' (it drives /usr/bin/chromium)",
            pytrace=False,
        )
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as p:
        context = launch(p, str(profile))
        try:
            yield context
        finally:
            context.close()


def page_errors(page: Page) -> list[str]:
    """Collects the page's uncaught exceptions and console errors (CSP
    violations among them) as they happen; assert it stays empty."""
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(f"uncaught: {error}"))
    page.on(
        "console",
        lambda message: (
            errors.append(f"console: {message.text}") if message.type == "error" else None
        ),
    )
    return errors


def until(page: Page, expression: str, timeout: float = TIMEOUT_MS / 1000) -> None:
    """Polls `expression` from here until it is truthy: page.wait_for_function
    evaluates it with eval in the page, which a Content-Security-Policy without
    'unsafe-eval' (matc view's, a webview's) rightly refuses."""
    deadline = time.monotonic() + timeout
    while not page.evaluate(expression):
        assert time.monotonic() < deadline, f"timed out waiting for {expression}"
        time.sleep(0.02)
