"""The knowledge-graph panel in a real headless Chromium: it opens focused on the facts people
gave (and their neighbours), the prior behind its toggle; an answer the robot doubts is drawn
dashed, apart from the held edges, with its belief and who said it.

What the page drew is read from the page itself: three.js' objects (``window.__viserMutable``,
viser's hook for end-to-end tests) and the scene tree the page received
(``window.__viserSceneTree``), and the panel's text.
"""

from __future__ import annotations

import pytest
from test_browser import _body, _dismiss_notifications, _input, _tab
from test_browser import _wait as wait_until  # the browser tests' one polling helper (tests/viz is on the path)

from bt_robot.live import GraphFact, LiveState
from bt_robot.viz import serve
from bt_robot.viz.demo import demo_scene, thor_facts
from bt_robot.viz.graph_model import DASHES, drawn_facts, is_held

pytestmark = [pytest.mark.browser, pytest.mark.slow]

HELD = GraphFact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1, True, belief=0.97, person="Ann")
CORRECTED = GraphFact("book.o", "ObjOnLoc", "shelf.l", "human-corrected", 2, belief=0.88, person="Cleo")
DOUBTED = GraphFact("apple.o", "ObjInRoom", "bathroom.r", "human-confirmed", 2, belief=0.31, person="Ben",
                    status="doubted")

# what the page holds: edge and node counts from three.js, the fact labels from its scene tree
PAGE_JS = """
const m = window.__viserMutable, out = {edges: null, doubted: null, nodes: null, labels: {}};
if (!m || !m.nodeRefFromName) return out;
function count(name, test, get) {
  const g = m.nodeRefFromName[name]; let n = null;
  if (g) g.traverse(o => { if (n === null && test(o)) n = get(o); });
  return n;
}
out.edges = count('/graph/edges', o => o.isLineSegments2, o => o.geometry.attributes.instanceStart.count);
out.doubted = count('/graph/doubted', o => o.isLineSegments2, o => o.geometry.attributes.instanceStart.count);
out.nodes = count('/graph/nodes', o => o.isInstancedMesh, o => o.count);
const tree = window.__viserSceneTree.getState();
for (const k of Object.keys(tree)) {
  const msg = tree[k] && tree[k].message;
  if (k.startsWith('/graph/facts/') && msg && msg.props) out.labels[k] = msg.props.text;
}
return out;
"""


def _wait(cond, timeout=60.0, what="condition"):
    return wait_until(cond, timeout, what)


def _page(drv) -> dict:
    return drv.execute_script(PAGE_JS)


@pytest.fixture(scope="module")
def graph_page(chromium):
    live = LiveState()
    live.publish_scene(demo_scene())
    facts = thor_facts(600) + [HELD, CORRECTED, DOUBTED]
    live.set_facts(facts)
    view = serve(live)
    chromium.get(view.url)
    _wait(lambda: "bt-robot live view" in _body(chromium), what="the page")
    yield chromium, live, view, facts
    view.stop()


def test_panel_opens_focused_on_the_facts_people_gave(graph_page):
    drv, live, view, facts = graph_page
    focused = drawn_facts(facts)
    held = [f for f in focused if is_held(f)]
    keys = {f.head for f in focused} | {f.tail for f in focused}
    # the page draws the focused graph: its held edges, its nodes; the prior's 600 are not there
    _wait(lambda: _page(drv)["edges"] == len(held) and _page(drv)["nodes"] == len(keys), what="the focused graph")
    assert len(held) < 60 < len(facts)  # far fewer than the prior
    for f in (HELD, CORRECTED):  # the facts people gave, and a neighbour at their nodes, are drawn
        assert f in held
    assert any(f.source == "prior" and "mug.o" in (f.head, f.tail) for f in held)
    people_nodes = {e for f in (HELD, CORRECTED, DOUBTED) for e in (f.head, f.tail)}
    assert all({f.head, f.tail} & people_nodes for f in held)  # each prior edge drawn touches one of their nodes
    _tab(drv, "Graph").click()
    _wait(lambda: "Facts people gave" in _body(drv) and "tick All prior facts for the rest" in _body(drv),
          what="the focus note")


def test_doubted_answer_is_drawn_dashed_with_its_belief_and_person(graph_page):
    drv, live, view, facts = graph_page
    page = _wait(lambda: (p := _page(drv))["doubted"] and p, what="the dashed edges")
    assert page["doubted"] == DASHES  # one doubted answer: its edge in dashes, in its own object
    held = [f for f in drawn_facts(facts) if is_held(f)]
    assert DOUBTED not in held and page["edges"] == len(held)  # never among the held edges
    texts = sorted(page["labels"].values())
    assert "? 0.31 · Ben" in texts and "0.97 · Ann" in texts and "0.88 · Cleo" in texts
    _tab(drv, "Graph").click()
    body = _wait(lambda: "doubted" in (b := _body(drv)) and "Ben" in b and b, what="the facts list")
    row = next(line for line in body.splitlines() if "apple.o" in line and "bathroom.r" in line)
    assert "0.31" in row and "Ben" in row and "doubted" in row
    # a node's facts table shows the belief and the person too
    view.select("apple.o")
    _wait(lambda: "told by" in _body(drv) and "(doubted)" in _body(drv), what="apple's facts table")


def test_prior_toggle_draws_the_whole_prior_and_back(graph_page):
    drv, live, view, facts = graph_page
    _tab(drv, "Graph").click()
    _dismiss_notifications(drv)
    box = _wait(lambda: _input(drv, "All prior facts"), what="the All prior facts checkbox")
    assert not box.is_selected()
    all_held = sum(1 for f in facts if is_held(f))
    focused_held = sum(1 for f in drawn_facts(facts) if is_held(f))
    drv.execute_script("arguments[0].click();", box)  # a click in the page, as a visitor's
    _wait(lambda: _page(drv)["edges"] == all_held, what="every held fact drawn")
    assert _page(drv)["doubted"] == DASHES  # the doubted answer stays dashed
    assert "Drawn: all" in _body(drv)
    drv.execute_script("arguments[0].click();", box)
    _wait(lambda: _page(drv)["edges"] == focused_held, what="the focused graph again")
