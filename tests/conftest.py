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


# The files that take longest (`pytest --durations`, summed per file, from a whole `-n 2` run), longest first. On several
# workers (`make test` runs `-n 2 --dist loadfile --no-loadscope-reorder`) each worker takes the
# next file in collection order, so these go first: the long ones start at once, side by side, and
# the many short files fill in behind them instead of a long one starting last.
LONGEST_FIRST = (
    "viz/test_browser.py", "test_fleet_ray.py", "test_experiment_fleet.py", "test_run_ends_early.py", "test_fleet.py",
    "test_check.py", "test_exam.py", "test_damaged_resume.py", "viz/test_browser_injection.py", "test_long_run.py",
    "kge/test_commands.py", "viz/test_browser_graph.py", "test_faults.py", "world/test_render_lazy.py",
    "kb/test_remote_writes.py", "test_web_human.py", "kb/test_queries.py", "world/test_sim.py",
    "kb/test_remote_answers.py", "test_reasoner.py", "kb/test_sparql_guard.py", "kb/test_sparql_safety.py",
    "test_prior_cache.py", "test_properties.py", "test_report.py", "test_config_types.py",
)


def pytest_collection_modifyitems(config, items) -> None:
    """Puts the files of :data:`LONGEST_FIRST` first, in its order (a stable sort: the tests of a
    file, and the other files, keep their order)."""
    here = os.path.dirname(os.path.abspath(__file__))
    rank = {os.path.join(here, *name.split("/")): i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(str(item.path), len(rank)))
