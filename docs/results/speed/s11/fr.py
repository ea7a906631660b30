import time, tempfile, collections
from pathlib import Path
from bt_robot.config import load_config
from bt_robot.robot import RobotRun
from bt_robot.world import nav
keys = collections.Counter(); tt = [0.0]
orig = nav.NavGrid._farthest_reached
def fr(self, pts, i, chunk=128):
    t = time.perf_counter(); r = orig(self, pts, i, chunk); tt[0] += time.perf_counter() - t
    keys[(i == 0, tuple(pts[i:]))] += 1
    return r
nav.NavGrid._farthest_reached = fr
cfg = load_config(None, {"sessions": 2}); cfg.world = {"render": False}
d = tempfile.mkdtemp(dir="/tmp/tick7")
run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
run.run(); run.close()
n = sum(keys.values()); first = sum(v for k, v in keys.items() if k[0]); later = n - first
print("calls", n, "time", round(tt[0], 3), "first-segment calls", first, "later calls", later, "distinct later keys", sum(1 for k in keys if not k[0]))
