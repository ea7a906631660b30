import sys, tempfile, time
from pathlib import Path
from bt_robot.config import load_config
from bt_robot.robot import RobotRun
cfg = load_config(None, {"sessions": 2})
cfg.world = {"render": False}
with tempfile.TemporaryDirectory(dir="/tmp/tick7") as d:
    run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
    t0 = time.perf_counter(); c0 = time.thread_time()
    s = run.run()
    w = time.perf_counter() - t0; c = time.thread_time() - c0
    q = run.ctx.counters.get("questions", 0)
    run.close()
print(f"{sys.argv[1] if len(sys.argv) > 1 else ''} ticks {s['ticks']} q {q} wall {w:.3f} cpu {c:.3f} q/min {60*q/w:.0f}")
