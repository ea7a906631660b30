"""Loop wall of the seeded run in-process: as it is, and with the loop blocking on the trainer
(its wait's timeout ignored), interleaved."""
import sys, time, tempfile, statistics
from pathlib import Path
from bt_robot.config import load_config
from bt_robot.robot import RobotRun
from bt_robot.tree.training import TrainingWorker
orig = TrainingWorker.wait
def run(block):
    TrainingWorker.wait = (lambda self, timeout: orig(self, 5.0)) if block else orig
    cfg = load_config(None, {"sessions": 2, "seed": 0}); cfg.world = {**cfg.world, "render": False}
    with tempfile.TemporaryDirectory() as d:
        r = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
        t = time.perf_counter(); s = r.run(); w = time.perf_counter() - t
        r.close()
    return w, s["ticks"], s["questions"]
res = {False: [], True: []}
for i in range(4):
    for b in (False, True):
        w, ticks, q = run(b); res[b].append(w); print(b, f"{w:.3f} s", ticks, q, flush=True)
for b, v in res.items():
    print("blocking" if b else "as is", f"min {min(v):.3f} median {statistics.median(v):.3f} max {max(v):.3f}")
