"""Benchmark of the live view's knowledge-graph panel.

Prints, for a graph of 300 entities and 2,000 facts (and a larger one), the time to push it
to a connected client, a real headless Chromium loading the page: from the first viser call
to the moment the page has applied the update (a marker written into a panel *after* the
graph messages shows up in the page's DOM; websocket messages arrive in order). Measured for

- a full refresh (new node and edge buffers, new labels: what a new entity causes),
- a position update (same buffers, new positions: what each layout step causes),

against peers measured in the same run: the marker alone (the page's round-trip floor), and
moving one box with the graph shown (the cost of one redraw of the scene, which on this
machine is done in software by SwiftShader).
Also the server-side costs: building the arrays, and a force-layout step.

    .venv/bin/python bench/bench_viz.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import threading
import time

import numpy as np

from bt_robot.live import LiveState
from bt_robot.viz import serve
from bt_robot.viz.demo import synthetic_graph
from bt_robot.viz.graph_model import build_arrays, graph_structure
from bt_robot.viz.layout import ForceLayout

FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync")
WAIT_JS = """
const marker = arguments[0], done = arguments[arguments.length - 1];
const found = () => document.body.innerText.includes(marker);
if (found()) { done(performance.now()); return; }
const obs = new MutationObserver(() => { if (found()) { obs.disconnect(); done(performance.now()); } });
obs.observe(document.body, {subtree: true, childList: true, characterData: true});
"""

FPS_JS = """
const done = arguments[arguments.length - 1]; let n = 0; const t0 = performance.now();
function f() { n++; if (performance.now() - t0 < 2000) requestAnimationFrame(f); else done(n / ((performance.now() - t0) / 1000)); }
requestAnimationFrame(f);
"""


def _driver(window: str = "1280,800"):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for f in FLAGS:
        opts.add_argument(f)
    opts.add_argument(f"--window-size={window}")
    opts.add_argument(f"--user-data-dir={tempfile.mkdtemp(prefix='bench-viz-')}")
    drv = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    drv.set_script_timeout(60)
    return drv


class Marker:
    def __init__(self, view, drv) -> None:
        self.view, self.drv, self.n = view, drv, 0

    def timed(self, push) -> tuple[float, float]:
        """(seconds from the start of ``push()`` until the page shows the marker sent after it,
        seconds ``push()`` itself took on the server)."""
        self.n += 1
        marker = f"bench-marker-{self.n}"
        arrived = threading.Event()

        def waiter() -> None:
            self.drv.execute_async_script(WAIT_JS, marker)
            arrived.set()

        th = threading.Thread(target=waiter)
        th.start()
        time.sleep(0.15)  # the observer is installed
        t0 = time.perf_counter()
        push()
        t_push = time.perf_counter() - t0
        self.view.panels["status"].md.content = marker
        arrived.wait(60)
        t1 = time.perf_counter()
        th.join()
        return t1 - t0, t_push


def _layout(n_entities: int, n_facts: int):
    facts = synthetic_graph(n_entities, n_facts, seed=1)
    keys, edges = graph_structure(facts)
    lay = ForceLayout()
    lay.set_graph(keys, edges)
    t0 = time.perf_counter()
    lay.step(20)
    step_ms = (time.perf_counter() - t0) / 20 * 1000
    lay.run(200)
    k, pos = lay.positions()
    return facts, k, pos, step_ms


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--window", default="1280,800", help="browser window size W,H (the page is rendered in software)")
    args = ap.parse_args()

    live = LiveState()
    view = serve(live)
    drv = _driver(args.window)
    drv.get(view.url)
    t0 = time.time()
    while "bt-robot live view" not in drv.find_element("tag name", "body").text:
        time.sleep(0.2)
    time.sleep(3)
    print(f"page loaded in {time.time() - t0:.1f} s (headless Chromium {args.window}, software WebGL)")
    marker = Marker(view, drv)
    origin = view.graph_origin
    try:
        floor = [marker.timed(lambda: None)[0] for _ in range(args.repeats)]
        f_med = statistics.median(floor) * 1000
        print(f"peer: marker alone (round-trip floor)           median {f_med:7.1f} ms  (n={args.repeats})")
        for n_ent, n_facts in ((300, 2000), (1000, 5000)):
            facts, keys, pos, step_ms = _layout(n_ent, n_facts)
            t0 = time.perf_counter()
            for _ in range(10):
                arrays = build_arrays(facts, keys, pos, origin=origin, spacing=18.0 / float(np.ptp(pos, axis=0).max()),
                                      label_spacing=18.0 / 16)
            build_ms = (time.perf_counter() - t0) / 10 * 1000

            def full():
                view.graph.shape = (-1, -1, -1)
                view.graph.draw(arrays)

            def move():
                jitter = arrays.positions + rng.normal(scale=0.01, size=arrays.positions.shape).astype(np.float32)
                moved = build_arrays(facts, keys, (jitter[:, :2] - np.array(origin[:2])) / 1.0, origin=origin,
                                     spacing=1.0, label_spacing=18.0 / 16)
                view.graph.draw(moved)

            rng = np.random.default_rng(0)
            fulls = [marker.timed(full) for _ in range(args.repeats)]
            moves = [marker.timed(move) for _ in range(args.repeats)]
            shown = statistics.median(marker.timed(lambda: None)[0] for _ in range(args.repeats)) * 1000
            box = view.viser_server.scene.add_box("/bench/box", dimensions=(0.3, 0.3, 0.3), color=(255, 0, 0))
            redraw = statistics.median(
                marker.timed(lambda: setattr(box, "position", tuple(rng.normal(size=3))))[0] for _ in range(args.repeats)) * 1000
            box.remove()
            fps = drv.execute_async_script(FPS_JS)
            fm, mm = (statistics.median(t for t, _ in r) * 1000 for r in (fulls, moves))
            fs, ms = (statistics.median(p for _, p in r) * 1000 for r in (fulls, moves))
            print(f"graph {n_ent} entities / {n_facts} facts: layout step {step_ms:.1f} ms, build arrays {build_ms:.1f} ms")
            print(f"  peer: marker alone with this graph shown       median {shown:7.1f} ms; page draws {fps:.1f} frames/s")
            print(f"  peer: move one box (one redraw of the scene)   median {redraw:7.1f} ms")
            print(f"  full refresh, until applied in the page        median {fm:7.1f} ms  ({fm / f_med:.1f}x the floor); server side {fs:.1f} ms")
            print(f"  position update, until applied in the page     median {mm:7.1f} ms  ({mm / f_med:.1f}x the floor); server side {ms:.1f} ms")
        _publisher_cost(drv, args.repeats)
    finally:
        drv.quit()
        view.stop()


def _publisher_cost(drv, repeats: int) -> None:
    """The tick thread's publishing cost without a view, and with a view serving a page."""
    from bt_robot.viz.demo import ScriptedRun

    live = LiveState()
    robot = ScriptedRun(live, question_every=10, facts=synthetic_graph(300, 2000))

    def steps(n: int = 200) -> float:
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            robot.step()
            times.append(time.perf_counter() - t0)
            time.sleep(0.01)
        return statistics.median(times) * 1000, max(times) * 1000

    alone = steps()
    view = serve(live)
    drv.get(view.url)
    time.sleep(5)
    served = steps()
    view.stop()
    print(f"publisher (scripted robot step, 300/2000 graph): alone median {alone[0]:.2f} ms (max {alone[1]:.1f}); "
          f"with the view serving a page median {served[0]:.2f} ms (max {served[1]:.1f}); ratio {served[0] / alone[0]:.2f}")


if __name__ == "__main__":
    main()
