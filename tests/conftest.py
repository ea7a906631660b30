"""Fixtures shared by the test folders."""

from __future__ import annotations

import os
import shutil
import tempfile

import pytest

# Selenium Manager must not send usage statistics from the browser tests
os.environ.setdefault("SE_AVOID_STATS", "true")

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
# headless, no sandbox (root), no GPU, and none of Chromium's background connections
CHROMIUM_FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--window-size=1100,720")


def new_chromium():
    """A new headless Chromium (a fresh profile) and a function that quits it and removes the profile."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="bt-robot-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in CHROMIUM_FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={profile}")
    drv = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    drv.set_page_load_timeout(30)

    def close() -> None:
        drv.quit()
        shutil.rmtree(profile, ignore_errors=True)

    return drv, close


@pytest.fixture
def second_chromium(chromium):
    """Another browser on the same page: a second, fresh client."""
    drv, close = new_chromium()
    yield drv
    close()


@pytest.fixture(scope="module")
def chromium():
    """Debian's headless Chromium driven by Selenium, with a fresh profile; skips where it is missing."""
    if not (os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)):
        pytest.skip("needs Debian's chromium and chromium-driver (scripts/setup-system.sh installs them)")
    drv, close = new_chromium()
    yield drv
    close()
