import time, tempfile, statistics
from pathlib import Path
from bt_robot.config import load_config
from bt_robot.robot import RobotRun
from bt_robot.kb import store
texts = []
orig = store.OxigraphBackend.update
def upd(self, text):
    texts.append(text); orig(self, text)
store.OxigraphBackend.update = upd
cfg = load_config(None, {"sessions": 1}); cfg.world = {"render": False}
d = tempfile.mkdtemp(dir="/tmp/tick7")
run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
texts.clear()
run.run(max_ticks=3000)
obs = [t for t in texts if "sosa" in t.lower() or "Observation" in t][:40]
print(len(texts), len(obs))
print(obs[0][:3000])
ox = run.kb._backend.ox
import pyoxigraph
from bt_robot.kb.terms import ALL_PREFIXES
# time re-running the same updates (idempotent-ish) vs parse-only of a SELECT of same size
t0 = time.perf_counter()
for t in obs: ox.update(t, prefixes=ALL_PREFIXES)
t1 = time.perf_counter()
ins = [t.split("INSERT DATA", 1)[1] if "INSERT DATA" in t else None for t in obs]
t2 = time.perf_counter()
for t in ins:
    if t: ox.update("INSERT DATA" + t, prefixes=ALL_PREFIXES)
t3 = time.perf_counter()
print(f"full {1e3*(t1-t0)/len(obs):.3f} ms, insert-only {1e3*(t3-t2)/len(obs):.3f} ms")
run.close()
