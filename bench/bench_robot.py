"""Benchmark of the robot's long run: the tree's own tick cost, the run's pace, peak memory.

Prints measured figures only (no asserts):
- the tree's own cost per tick (world stepping and rendering excluded), next to a peer measured
  in the same run: a py_trees tree of the same shape whose behaviours do nothing but return
  what makes every node be ticked (but those a sequence with memory resumes past);
- a real run of the default apartment (SAPIEN rendering, Oxigraph KB, ANALOGY training,
  simulated human) for N sessions: questions per wall minute, simulated hours per wall minute,
  wall seconds per session, and the process's peak resident memory; then the same without
  rendering (the ray-cast world), with the ratio; and the tick loop's questions per CPU minute of
  its own thread (a figure a loaded machine stretches less than the wall's);
- each run's looks: the first (with SAPIEN, where the CPU renderer builds its pipelines, a cost
  paid once a process), the median of the others, and the loop's pace less that first look.

Start-up against ``import torch``: bench/bench_startup.py.

    .venv/bin/python bench/bench_robot.py [--sessions 2]
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import py_trees


def peer_tree(shape: py_trees.behaviour.Behaviour) -> py_trees.behaviour.Behaviour:
    """A tree of ``shape``'s shape whose leaves do nothing but return what makes every node run
    each tick: in a sequence all children succeed but the last, in a selector all fail but the
    last, and that last child returns what its parent must (the root: RUNNING). Composites keep
    their memory flag, so a sequence with memory resumes at its running child as the real one
    does (19 of the default tree's 20 nodes after the first tick)."""
    leaf = {"success": py_trees.behaviours.Success, "failure": py_trees.behaviours.Failure,
            "running": py_trees.behaviours.Running}

    def copy(node, want: str):
        if not isinstance(node, py_trees.composites.Composite):
            return leaf[want](node.name)
        others = "success" if isinstance(node, py_trees.composites.Sequence) else "failure"
        wants = [others] * (len(node.children) - 1) + [want]
        return type(node)(node.name, memory=getattr(node, "memory", False),
                          children=[copy(c, w) for c, w in zip(node.children, wants)])

    return copy(shape, "running")


def peer_tick_ms(shape: py_trees.behaviour.Behaviour, ticks: int = 20000) -> float:
    """Milliseconds per tick of :func:`peer_tree`."""
    tree = py_trees.trees.BehaviourTree(peer_tree(shape))
    t0 = time.perf_counter()
    for _ in range(ticks):
        tree.tick()
    return 1000 * (time.perf_counter() - t0) / ticks


def run_once(sessions: int, render: bool) -> dict:
    from bt_robot.config import load_config
    from bt_robot.robot import RobotRun

    cfg = load_config(None, {"sessions": sessions})
    cfg.world = {"render": render}
    with tempfile.TemporaryDirectory() as d:
        run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
        looks: list[float] = []
        look = run.world.look

        def timed_look():
            t = time.perf_counter()
            out = look()
            looks.append(time.perf_counter() - t)
            return out

        run.world.look = timed_look  # each look's wall time (the first: the renderer builds its pipelines)
        try:
            t0, c0 = time.perf_counter(), time.thread_time()
            stats = run.run()
            wall = time.perf_counter() - t0
            stats["looks"] = looks
            stats["loop_cpu"] = time.thread_time() - c0  # the tick loop's own thread: what a loaded machine does not stretch
            stats["peer_tick_ms"] = peer_tick_ms(run.tree.root)
            stats["questions"] = run.ctx.counters.get("questions", 0)
            stats["wall"] = wall
            stats["nodes"] = sum(1 for _ in run.tree.root.iterate())
        finally:
            run.close()
    return stats


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sessions", type=int, default=2)
    args = ap.parse_args()
    rows = []
    for render in (True, False):
        s = run_once(args.sessions, render)
        rows.append((render, s))
        label = "SAPIEN rendering" if render else "ray-cast, no rendering"
        print(f"[{label}] {args.sessions} sessions, {s['ticks']} ticks, {s['questions']} questions in {s['wall']:.1f} s wall "
              f"({60 * s['questions'] / s['wall']:.1f} questions/min, {60 * s['sim_hours'] / s['wall']:.2f} simulated h per wall min, "
              f"{s['wall'] / args.sessions:.1f} s per session)")
        print(f"    tick loop's thread CPU {s['loop_cpu']:.1f} s: {60 * s['questions'] / max(s['loop_cpu'], 1e-9):.0f} questions per "
              f"CPU minute of the loop (rendering's own threads not counted)")
        lk = sorted(s["looks"][1:]) or [0.0]
        first = s["looks"][0] if s["looks"] else 0.0
        print(f"    {len(s['looks'])} looks: the first {first:.2f} s, then median {1000 * lk[len(lk) // 2]:.1f} ms; the loop less its "
              f"first look: {60 * s['questions'] / max(s['wall'] - first, 1e-9):.0f} questions per minute")
        print(f"    tree tick, its own cost: median {s['tick_ms_median']:.3f} ms, p99 {s['tick_ms_p99']:.3f} ms "
              f"({s['nodes']} nodes); peer (same shape, no-op leaves, every node reached each tick) {s['peer_tick_ms']:.3f} ms: "
              f"ratio {s['tick_ms_median'] / s['peer_tick_ms']:.2f}x")
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory of this process (both runs): {peak_mb:.0f} MB")
    (r1, a), (r2, b) = rows
    print(f"rendering costs {a['wall'] / max(b['wall'], 1e-9):.2f}x the wall time of the ray-cast world "
          f"(questions/min {60 * a['questions'] / a['wall']:.1f} vs {60 * b['questions'] / b['wall']:.1f})")


if __name__ == "__main__":
    main()
