"""bench/bench_robot.py's no-render run alone (its run_once, render False): questions per wall
minute and per CPU minute of the tick loop's thread, the tree's own tick cost.

    PYTHONPATH=CHECKOUT python bench_norender.py [--sessions 2]     CHECKOUT's bench and code
"""

import argparse
import sys
from pathlib import Path

ap = argparse.ArgumentParser()
ap.add_argument("--sessions", type=int, default=2)
args = ap.parse_args()
sys.path.insert(0, str(Path.cwd() / "bench"))
from bench_robot import run_once  # noqa: E402

s = run_once(args.sessions, False)
print(f"{args.sessions} sessions, {s['ticks']} ticks, {s['questions']} questions in {s['wall']:.2f} s wall: "
      f"{60 * s['questions'] / s['wall']:.1f} questions/min; loop thread CPU {s['loop_cpu']:.2f} s: "
      f"{60 * s['questions'] / max(s['loop_cpu'], 1e-9):.0f} questions per CPU minute; tick median {s['tick_ms_median']:.4f} ms")
