import cProfile, pstats, tempfile, time
from pathlib import Path
import torch, matplotlib, oxrdflib, rdflib.plugins.sparql  # imports out of the picture
from bt_robot.config import load_config
from bt_robot.robot import RobotRun
import bt_robot.kge.learner, bt_robot.reasoner, bt_robot.report, bt_robot.tree.build, bt_robot.hri
cfg = load_config(None, {"sessions": 1}); cfg.world = {"render": False}
d = tempfile.mkdtemp(dir="/tmp/tick7")
RobotRun(cfg, Path(d) / "warm", log=lambda s: None).open().close()
t = time.perf_counter()
pr = cProfile.Profile(); pr.enable()
run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
run.run(max_ticks=1)
pr.disable()
print("open+tick", time.perf_counter() - t)
pstats.Stats(pr).sort_stats("cumtime").print_stats(45)
run.close()
