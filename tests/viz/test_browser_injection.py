"""Script injection through the page's Markdown boxes, in a real headless Chromium with two
clients: what one visitor types (a SPARQL literal, an entity name) and what the KB holds (a fact's
key) is shown as text to everyone, and runs in no browser."""

from __future__ import annotations

import time

import pytest
from test_browser import _wait as wait_until  # the browser tests' one polling helper (tests/viz is on the path)

from bt_robot.kb import KnowledgeBase
from bt_robot.kb.safety import PageQueries
from bt_robot.live import GraphFact, LiveState
from bt_robot.viz import serve

pytestmark = [pytest.mark.browser, pytest.mark.slow]

# viser drops <script> and onerror, but an iframe's srcdoc runs in the page's origin
PAYLOAD = '<iframe srcdoc="<script>parent.window.__bt13 = (parent.window.__bt13 || 0) + 1</script>"></iframe>'
SPARQL = 'SELECT ?x WHERE { BIND("```\\n' + PAYLOAD.replace('"', '\\"') + '\\n```" AS ?x) }'
BAD_KEY = "a`b" + PAYLOAD + "`.o"
URL = "http://evil.example/steal"


def _wait(cond, timeout=40.0, what="condition"):
    return wait_until(cond, timeout, what)


def _body(drv) -> str:
    from selenium.webdriver.common.by import By

    return drv.find_element(By.TAG_NAME, "body").text


def _tab(drv, label):
    from selenium.webdriver.common.by import By

    return _wait(lambda: next((e for e in drv.find_elements(By.XPATH, f"//*[@role='tab'][normalize-space()='{label}']")
                               if e.is_displayed()), None), what=f"the {label} tab")


def _field(drv, label, tag="input"):
    from selenium.webdriver.common.by import By

    xpath = f"//label[normalize-space()='{label}']/ancestor::div[contains(@class,'mantine-Flex-root')][1]//{tag}"
    return _wait(lambda: next((e for e in drv.find_elements(By.XPATH, xpath) if e.is_displayed()), None),
                 what=f"the {label} field")


def _button(drv, label):
    from selenium.webdriver.common.by import By

    return _wait(lambda: next((b for b in drv.find_elements(By.XPATH, f"//button[normalize-space()=\"{label}\"]")
                               if b.is_displayed()), None), what=f"the {label} button")


def _injected(drv) -> dict:
    from selenium.webdriver.common.by import By

    return {"ran": drv.execute_script("return window.__bt13 || 0"),
            "iframes": len(drv.find_elements(By.TAG_NAME, "iframe")),
            "links": [a.get_attribute("href") for a in drv.find_elements(By.TAG_NAME, "a")
                      if "evil.example" in (a.get_attribute("href") or "")]}


def test_typed_and_stored_markup_is_text_in_both_browsers(tmp_path, chromium, second_chromium):
    live = LiveState()
    kb = KnowledgeBase.open(tmp_path / "kb")
    live.sparql_handler = PageQueries(kb)  # the robot's page handler (PageHandlers.sparql in bt_robot.robot)
    live.set_facts([GraphFact("mug.o", "ObjInRoom", "kitchen.r", "prior", 0),
                    GraphFact(BAD_KEY, "ObjInRoom", "kitchen.r", "human-confirmed", 1),
                    GraphFact("mug.o", "ObjInRoom", URL, "human-confirmed", 1)])
    view = serve(live)
    first, second = chromium, second_chromium
    try:
        first.get(view.url)
        _wait(lambda: "bt-robot live view" in _body(first), what="the page")

        # 1. the page's SPARQL box: a literal that closes a ``` fence and holds an iframe
        _tab(first, "Chat").click()
        box = _field(first, "SPARQL (read-only)", "textarea")
        box.clear()
        box.send_keys(SPARQL)
        _wait(lambda: view.panels['chat'].sparql_text.value == SPARQL, what="the query at the server")
        _button(first, "Run query").click()
        _wait(lambda: "iframe srcdoc" in _body(first), what="the result shown as text")

        # 2. "did you mean": a typed name close to the stored key
        _tab(first, "Graph").click()
        entity = _field(first, "Entity")
        typed = BAD_KEY[:-4]  # close to the key, not it: the page suggests the key
        entity.send_keys(typed)
        _wait(lambda: view.graph.entity_text.value == typed, what="the typed entity at the server")
        _button(first, "Show facts").click()
        _wait(lambda: "Did you mean" in _body(first) and "parent.window.__bt13" in _body(first),
              what="the suggestion shown as text")

        # 3. the facts panel of the key (and a tail that looks like a URL)
        view.select(BAD_KEY)
        _wait(lambda: "1 facts" in _body(first) and "`.o" in _body(first), what="the key's facts panel")
        view.select("mug.o")
        _wait(lambda: URL in _body(first), what="mug's facts with the URL-like tail")

        # a second, fresh client gets the shared boxes as they are now
        second.get(view.url)
        _wait(lambda: "bt-robot live view" in _body(second), what="the page in the second browser")
        _tab(second, "Chat").click()
        _wait(lambda: "iframe srcdoc" in _body(second), what="the SPARQL result in the second browser")
        _tab(second, "Graph").click()
        _wait(lambda: URL in _body(second), what="the facts panel in the second browser")
        time.sleep(1.0)  # an iframe's script would have run by now
        for drv in (first, second):
            assert _injected(drv) == {"ran": 0, "iframes": 0, "links": []}
    finally:
        view.stop()
        kb.close()
