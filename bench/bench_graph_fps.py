"""Frames per second of the live view's knowledge-graph panel with 2,000 edges, in headless
Chromium's software WebGL (SwiftShader: this machine has no GPU), before and after a change.

Each variant is a child process that serves the page for one ``LiveState``: the demo apartment
and 2,000 facts (1,900 of THOR_U's prior, 60 given by people, 20 of them doubted answers, 40
predicted), with every fact drawn (the prior toggle on). ``--before DIR`` serves the same page
from another checkout, e.g. main's (``git worktree add /tmp/bt-before main``): the child imports
``bt_robot`` from DIR. One headless Chromium (``?fixedDpr=1``: viser's adaptive resolution off,
so both draw the same pixels) loads each variant in turn and counts the frames the page renders
(``scene.onBeforeRender``, three.js calls it once a frame) over a few seconds while the camera
orbits the graph (``cameraControl.rotate`` each animation frame):

- *laying out*: right after the layout was restarted from scratch, so positions stream in;
- *settled*: after the layout has settled (nothing but the camera moves).

A further variant serves this code with the prior's toggle off: the graph as the page opens
(focused: the facts people gave and their neighbours, about 360 edges of the 2,000).

The peer in the same run: the same page and browser with no facts (the apartment alone, the
ceiling for this browser on this machine). Printed: frames/s per variant and phase (median of
``--repeats``), their ratio to the peer, and after/before. No figure is asserted.

    .venv/bin/python bench/bench_graph_fps.py --before /tmp/bt-before [--seconds 4] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve()
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync")

ORBIT_JS = """
const secs = arguments[0], done = arguments[arguments.length - 1];
const m = window.__viserMutable, cc = m.cameraControl;
let renders = 0, frames = 0;
const before = m.scene.onBeforeRender;
m.scene.onBeforeRender = function () { renders++; };
const t0 = performance.now();
function f() {
  frames++;
  cc.rotate(0.004, 0, false);
  m.requestRender();
  const t = performance.now() - t0;
  if (t < secs * 1000) requestAnimationFrame(f);
  else { m.scene.onBeforeRender = before; done({renders: renders, frames: frames, seconds: t / 1000}); }
}
requestAnimationFrame(f);
"""

DRAWN_JS = """
const m = window.__viserMutable;
if (!m || !m.scene || !m.cameraControl) return -1;
const edges = m.nodeRefFromName['/graph/edges'];
return edges ? 1 : 0;
"""


# ---- the facts (plain dicts: the child builds GraphFacts with whichever fields its code knows) ----
def bench_facts(n_prior: int = 1900, n_people: int = 60, n_doubted: int = 20, n_predicted: int = 40,
                seed: int = 0) -> list[dict]:
    import numpy as np

    from bt_robot.paths import THOR_U_DIR
    from bt_robot.tsv import read_tsv

    triples = [tuple(t) for _, t in read_tsv(THOR_U_DIR / "all.tsv")]
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(triples))
    prior = [triples[i] for i in order[:n_prior]]
    out = [dict(head=h, relation=r, tail=t, source="prior", session=0) for h, r, t in prior]
    seen = set(prior)
    by_rel: dict[str, list[tuple[str, str]]] = {}
    for h, r, t in triples:
        by_rel.setdefault(r, []).append((h, t))
    rels = sorted(r for r in by_rel if r.startswith("Obj"))
    people = ("Ann", "Ben", "Cleo")
    made = 0
    while made < n_people + n_predicted:
        r = rels[int(rng.integers(len(rels)))]
        heads = by_rel[r]
        h = heads[int(rng.integers(len(heads)))][0]
        t = heads[int(rng.integers(len(heads)))][1]
        if (h, r, t) in seen:
            continue
        seen.add((h, r, t))
        if made < n_people:
            doubted = made < n_doubted
            source = "human-corrected" if made % 7 == 3 else "human-confirmed"
            out.append(dict(head=h, relation=r, tail=t, source=source,
                            session=1 + made % 4, new=made % 5 == 0,
                            belief=round(float(rng.uniform(0.1, 0.45) if doubted else rng.uniform(0.8, 0.99)), 2),
                            person=people[made % 3], status="doubted" if doubted else "held"))
        else:
            out.append(dict(head=h, relation=r, tail=t, source="predicted", session=4))
        made += 1
    return out


# ---- the child: serves one variant and answers the parent's commands on stdin ----------------------
def serve_child(n_facts: int, focused: bool = False) -> None:
    import dataclasses

    import numpy as np

    import bt_robot
    from bt_robot.live import GraphFact, LiveState
    from bt_robot.viz import serve
    from bt_robot.viz.demo import demo_scene

    names = {f.name for f in dataclasses.fields(GraphFact)}
    live = LiveState()
    live.publish_scene(demo_scene())
    facts = bench_facts()[:n_facts] if n_facts else []
    live.set_facts([GraphFact(**{k: v for k, v in d.items() if k in names}) for d in facts])
    view = serve(live)
    if hasattr(view, "set_show_prior") and not focused:  # the focused panel: draw everything, as its toggle does
        view.set_show_prior(True)
    print(json.dumps({"url": view.url, "code": str(Path(bt_robot.__file__).parent.parent), "facts": len(facts)}),
          flush=True)
    layout = view.layout_thread.layout
    rng = np.random.default_rng(1)
    for line in sys.stdin:
        cmd = line.strip()
        if cmd == "relayout":  # every node back to a random start, hot: the layout runs from scratch
            with layout._lock:
                n = len(layout._pos)
                layout._pos = rng.normal(scale=layout.k * max(1.0, np.sqrt(n)) * 0.5, size=(n, 2))
                layout._temperature = 0.12
                layout.version += 1
            view.layout_thread._wake.set()
            print(json.dumps({"ok": True}), flush=True)
        elif cmd == "settled":
            print(json.dumps({"settled": bool(layout.settled), "pushes": view.stats.graph_pushes}), flush=True)
        elif cmd == "quit":
            break
    view.stop()


class Child:
    def __init__(self, code: Path | None, n_facts: int, focused: bool = False) -> None:
        env = dict(os.environ)
        if code is not None:
            env["PYTHONPATH"] = str(code) + os.pathsep + env.get("PYTHONPATH", "")
        cmd = [sys.executable, str(HERE), "--serve", str(n_facts)] + (["--focused"] if focused else [])
        self.proc = subprocess.Popen(cmd, env=env, text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, cwd=str(code or HERE.parent.parent))
        self.info = self._read()

    def _read(self) -> dict:
        assert self.proc.stdout is not None
        while True:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("the serving child exited")
            if line.startswith("{"):
                return json.loads(line)

    def ask(self, cmd: str) -> dict:
        assert self.proc.stdin is not None
        self.proc.stdin.write(cmd + "\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        try:
            assert self.proc.stdin is not None
            self.proc.stdin.write("quit\n")
            self.proc.stdin.close()
            self.proc.wait(timeout=10)
        except Exception:
            self.proc.kill()


def _driver(window: str):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for f in FLAGS:
        opts.add_argument(f)
    opts.add_argument(f"--window-size={window}")
    opts.add_argument(f"--user-data-dir={tempfile.mkdtemp(prefix='bench-fps-')}")
    drv = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    drv.set_script_timeout(120)
    return drv


def _wait(cond, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            v = cond()
        except Exception:  # also a page too busy to answer (a software renderer compiling shaders)
            v = None
        if v:
            return v
        time.sleep(0.2)
    raise RuntimeError(f"timed out waiting for {what}")


def _fps(drv, seconds: float) -> float:
    r = _wait(lambda: drv.execute_async_script(ORBIT_JS, seconds), 600, "a measurement")
    return r["renders"] / r["seconds"]


def measure(drv, child: Child, seconds: float, repeats: int, graph: bool) -> dict[str, list[float]]:
    drv.get(child.info["url"] + "?fixedDpr=1")
    _wait(lambda: drv.execute_script(DRAWN_JS) == (1 if graph else 0) and drv.execute_script(DRAWN_JS) >= 0, 90,
          "the page and its graph")
    _wait(lambda: drv.execute_script(
        "document.querySelectorAll('.mantine-Notification-closeButton').forEach(b => b.click()); return 1;"), 600,
        "the page to answer")
    time.sleep(2.0)
    out: dict[str, list[float]] = {"laying out": [], "settled": []}
    for _ in range(repeats):
        if graph:
            child.ask("relayout")
            time.sleep(0.5)
            out["laying out"].append(_fps(drv, seconds))
            _wait(lambda: child.ask("settled")["settled"], 180, "the layout to settle")
            time.sleep(1.0)  # the last positions pushed and drawn
        out["settled"].append(_fps(drv, seconds))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--before", type=Path, default=None, help="a checkout of the code to compare with (e.g. main's)")
    ap.add_argument("--seconds", type=float, default=4.0, help="seconds of orbiting per measurement")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--window", default="1280,800", help="browser window W,H")
    ap.add_argument("--serve", type=int, default=None, help=argparse.SUPPRESS)  # child mode: serve N facts
    ap.add_argument("--focused", action="store_true", help=argparse.SUPPRESS)  # child: leave the prior's toggle off
    args = ap.parse_args()
    if args.serve is not None:
        serve_child(args.serve, args.focused)
        return

    variants: list[tuple[str, Path | None, int, bool]] = [("peer: no facts", None, 0, False)]
    if args.before is not None:
        variants.append(("before", args.before.resolve(), 2000, False))
    variants.append(("after", None, 2000, False))
    variants.append(("after, as the page opens (focused)", None, 2000, True))
    results: dict[str, dict[str, float]] = {}
    for name, code, n, focused in variants:  # a fresh browser for each: no state carried from one page to the next
        drv = _driver(args.window)
        child = Child(code, n, focused)
        try:
            print(f"{name}: {child.info['facts']} facts, bt_robot from {child.info['code']}", flush=True)
            r = measure(drv, child, args.seconds, args.repeats, graph=n > 0)
            results[name] = {k: statistics.median(v) for k, v in r.items() if v}
            for k, v in r.items():
                if v:
                    runs = ", ".join(f"{x:.2f}" for x in v)
                    print(f"  {k:11s} {statistics.median(v):6.2f} frames/s  (runs: {runs})", flush=True)
        finally:
            child.close()
            drv.quit()
    peer = results["peer: no facts"]["settled"]
    print(f"\nheadless Chromium {args.window}, software WebGL, orbiting {args.seconds:.0f} s, "
          f"median of {args.repeats}; load average {os.getloadavg()[0]:.1f}")
    print(f"peer (apartment, no facts): {peer:.2f} frames/s")
    for name in ("before", "after", "after, as the page opens (focused)"):
        if name in results:
            r = results[name]
            print(f"{name}: laying out {r['laying out']:.2f} frames/s ({r['laying out'] / peer:.2f} x peer), "
                  f"settled {r['settled']:.2f} frames/s ({r['settled'] / peer:.2f} x peer)")
    if "before" in results:
        b = results["before"]
        for name in ("after", "after, as the page opens (focused)"):
            a = results[name]
            print(f"{name} / before: laying out {a['laying out'] / b['laying out']:.2f} x, "
                  f"settled {a['settled'] / b['settled']:.2f} x")


if __name__ == "__main__":
    main()
