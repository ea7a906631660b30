"""The page in a real headless Chromium (Debian's chromium + chromium-driver, via Selenium).

Run only these: ``pytest -m browser``; skip them: ``pytest -m "not browser"``.
Set ``BT_ROBOT_SAVE_SCREENSHOT=docs/images/view.png`` to keep the screenshot.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from bt_robot.live import LiveState
from bt_robot.viz import serve
from bt_robot.viz.demo import ScriptedRun

pytestmark = [pytest.mark.browser, pytest.mark.slow]

@pytest.fixture(scope="module")
def driver(chromium):
    return chromium


def _wait(cond, timeout=20.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            value = cond()
        except Exception:
            value = None
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _button(drv, label):
    from selenium.webdriver.common.by import By

    for b in drv.find_elements(By.XPATH, f"//button[normalize-space()=\"{label}\"]"):
        if b.is_displayed():
            return b
    return None


def _tab(drv, label):
    from selenium.webdriver.common.by import By

    return _wait(lambda: next((e for e in drv.find_elements(By.XPATH, f"//*[@role='tab'][normalize-space()='{label}']")
                               if e.is_displayed()), None), what=f"the {label} tab")


def _input(drv, label):
    from selenium.webdriver.common.by import By

    xpath = f"//label[normalize-space()='{label}']/ancestor::div[contains(@class,'mantine-Flex-root')][1]//input"
    return next((e for e in drv.find_elements(By.XPATH, xpath) if e.is_displayed()), None)


def _dismiss_notifications(drv):
    # viser warns about software WebGL in a toast; close it so it does not cover the scene
    drv.execute_script(
        "document.querySelectorAll('.mantine-Notification-closeButton, button.mantine-CloseButton-root')"
        ".forEach(b => b.click());"
    )


@pytest.fixture(scope="module")
def page(driver):
    """One scripted robot, one server, one loaded page for the tests below (the first load is
    slow: the software renderer compiles its shaders)."""
    from selenium.webdriver.common.by import By

    live = LiveState()
    robot = ScriptedRun(live, question_every=3)
    for _ in range(8):  # drive a little, ask the first question; no thread, so nobody takes the answer
        robot.step()
    assert live.question is not None
    view = serve(live)
    view.set_show_prior(True)  # nobody has answered yet: the focused panel would be empty (test_browser_graph.py)
    driver.get(view.url)
    _wait(lambda: "Is the mug usually in the kitchen?" in driver.find_element(By.TAG_NAME, "body").text,
          timeout=40, what="the question in the panel")
    _wait(lambda: (b := _button(driver, "Yes")) is not None and b.is_enabled(), timeout=40, what="an enabled Yes button")
    yield live, robot, view
    view.stop()


def _body(drv) -> str:
    from selenium.webdriver.common.by import By

    return drv.find_element(By.TAG_NAME, "body").text


def test_page_draws_and_yes_reaches_the_tree(driver, page, tmp_path):
    live, robot, view = page
    qid = live.question.id
    _wait(lambda: view.stats.graph_pushes >= 2, what="the graph pushed")
    _dismiss_notifications(driver)
    shot = tmp_path / "view.png"

    def drawn():  # a screenshot once the software renderer has drawn the scene (slower on a loaded machine)
        driver.save_screenshot(str(shot))
        img = cv2.imread(str(shot))
        if img is None or img.shape[0] <= 400:
            return None
        scene = img[150:-50, : img.shape[1] * 2 // 3]
        many = len(np.unique((scene // 32).reshape(-1, 3), axis=0)) > 12
        return [img] if float(img.std()) > 20 and float(scene.std()) > 10 and many else None

    (img,) = _wait(drawn, timeout=60, what="the scene drawn")
    assert img is not None and img.shape[0] > 400
    # not blank: the page has contrast, and the 3D scene (left of the panel) is drawn, not one flat colour
    assert float(img.std()) > 20
    scene = img[150:-50, : img.shape[1] * 2 // 3]
    assert float(scene.std()) > 10
    quant = (scene // 32).reshape(-1, 3)
    assert len(np.unique(quant, axis=0)) > 12  # many colours: graph nodes, edges, furniture
    text = _body(driver)
    for expected in ("bt-robot live view", "Robot asks", "Yes", "No", "Don't know", "Tree", "Graph", "Learning"):
        assert expected in text
    save = os.environ.get("BT_ROBOT_SAVE_SCREENSHOT")
    if save:
        small = cv2.resize(img, (img.shape[1] * 2 // 3, img.shape[0] * 2 // 3), interpolation=cv2.INTER_AREA)
        Path(save).parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(save, small, [cv2.IMWRITE_PNG_COMPRESSION, 9])

    _button(driver, "Yes").click()
    answer = _wait(lambda: live.take_answer(qid), what="the answer in the LiveState")
    assert answer == "yes"
    assert live.take_answer(qid) is None  # taken once


def test_tree_tab_and_entity_lookup(driver, page):
    live, robot, view = page
    _tab(driver, "Tree").click()
    _wait(lambda: "Hz" in _body(driver) and "tip" in _body(driver), what="the tree panel")
    assert "Wait for answer" in _body(driver)
    _tab(driver, "Graph").click()
    box = _wait(lambda: _input(driver, "Entity"), what="the Entity box")
    box.send_keys("mug.o")
    box.send_keys("\n")
    _wait(lambda: view.graph.entity_text.value == "mug.o", what="the typed entity at the server")
    _button(driver, "Show facts").click()
    _wait(lambda: "mug.o" in _body(driver) and "ObjInRoom" in _body(driver), what="mug's facts")
