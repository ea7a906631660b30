"""The page is the human: a real robot run (tree, KB, embedding, world without rendering) served
on viser, a real headless Chromium clicks "Yes", and the confirmed fact lands in the KB."""

from __future__ import annotations

import threading
import time

import pytest

from bt_robot.config import load_config
from bt_robot.live import LiveState
from bt_robot.robot import RobotRun

pytestmark = [pytest.mark.browser, pytest.mark.slow]



def _wait(cond, timeout=60.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            v = cond()
        except Exception:  # noqa: BLE001 - the page may be re-rendering
            v = None
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def test_yes_clicked_in_the_page_is_stored_by_the_tree(tmp_path, chromium):
    from selenium.webdriver.common.by import By

    from bt_robot.viz import serve

    live = LiveState()
    # the page's path to the KB, with every answer a fact (the belief model would keep a first yes
    # to an embedding guess as a doubted answer; tests/tree/test_belief_tree.py tests that)
    cfg = load_config(None, {"scene": "small", "sessions": 1, "human": "web", "relation_rule": "least_known", "answer_timeout": 120.0,
                             "facts_per_session": 50, "seed": 1, "belief": {"model": "trust"}})
    cfg.world = {"render": False}
    run = RobotRun(cfg, tmp_path / "run", live=live, log=lambda s: None).open()
    view = serve(live, host="127.0.0.1", port=0)
    stop = threading.Event()

    def loop():
        while not stop.is_set() and not run.done:
            run.tick()
            time.sleep(0.01)

    ticker = threading.Thread(target=loop, daemon=True)
    ticker.start()
    drv = chromium
    try:
        pending = _wait(lambda: live.question if live.question and live.question.kind == "yes_no" else None,
                        what="the robot's first yes/no question")
        q = run.bb.get("question")
        assert q.id == pending.id
        drv.get(view.url)
        _wait(lambda: q.text in drv.find_element(By.TAG_NAME, "body").text, what="the question on the page")

        def yes_button():
            for b in drv.find_elements(By.XPATH, '//button[normalize-space()="Yes"]'):
                if b.is_displayed() and b.is_enabled():
                    return b
            return None

        _wait(yes_button, what="an enabled Yes button").click()
        facts = _wait(lambda: [f for f in run.kb.facts_about(q.head) if f.question_id == q.id], what="the stored fact")
        assert facts[0].source == "human-confirmed"
        assert (facts[0].head, facts[0].relation, facts[0].tail) == (q.head, q.relation, q.tail)
        assert facts[0].person == "web"
    finally:
        stop.set()
        ticker.join(10)
        view.stop()
        run.close()
