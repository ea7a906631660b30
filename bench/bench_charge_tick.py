"""Benchmark of a charging tick: ``RobotRun.tick()`` at the dock, world step and recording included.

A seeded two-session run of the default apartment without rendering is driven until the robot
charges at the dock with its battery below 0.2; then ``--repeat`` stretches of ``--ticks`` ticks
are timed by the thread's CPU clock. Prints measured figures only (min, median, max microseconds
a tick), no asserts. Most of a run's ticks are such ticks (76,374 of 85,529 in
``run --no-render --seed 0 --sessions 2`` on main at 9b1a11f: docs/results/speed/s11/counts.txt);
compare commits by running this on each in turn.

    .venv/bin/python bench/bench_charge_tick.py [--ticks 1500] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ticks", type=int, default=1500)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from bt_robot.config import load_config
    from bt_robot.robot import Recorder, RobotRun

    cfg = load_config(None, {"sessions": 2, "seed": 0})
    cfg.world = {"render": False}
    with tempfile.TemporaryDirectory() as d:
        run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
        try:
            recorder = Recorder(run.run_dir, run.bb, run._robot_state, every=run.record_every)
            recorder.attach(run.tree)
            run._recorder = recorder  # as RobotRun.run records: tree.jsonl and robot.jsonl lines every 50 ticks
            while True:
                run.tick()
                tip = run.tree.tip()
                if tip is not None and tip.name.startswith("ChargeUntil") and run.world.battery.level < 0.2:
                    break
            costs = []
            for _ in range(args.repeat):
                c0 = time.thread_time()
                for _ in range(args.ticks):
                    run.tick()
                costs.append(1e6 * (time.thread_time() - c0) / args.ticks)
            tip = run.tree.tip()
            still = tip is not None and tip.name.startswith("ChargeUntil")
            print(f"charging tick (RobotRun.tick, world step and recording included), thread CPU over {args.repeat} x "
                  f"{args.ticks} ticks: min {min(costs):.2f} median {statistics.median(costs):.2f} max {max(costs):.2f} us"
                  f" (battery {run.world.battery.level:.3f} at the end, {'still charging' if still else 'NOT charging'})")
            recorder.detach(run.tree)
            recorder.close()
        finally:
            run.close()


if __name__ == "__main__":
    main()
