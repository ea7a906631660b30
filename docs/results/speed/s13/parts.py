"""Wall seconds of parts of a seeded 2-session no-render run (in-process, as bench_robot runs it):
the loop, the ticks while the trainer is busy, and named functions (inclusive; a nested call of the
same name not counted twice)."""
import sys, time, tempfile, importlib
from pathlib import Path
from bt_robot.config import load_config
from bt_robot.robot import RobotRun

PARTS = [("bt_robot.sessions", "SessionManager", "prepare"), ("bt_robot.sessions", "SessionManager", "measure"),
         ("bt_robot.sessions", "SessionManager", "checkpoint"), ("bt_robot.sessions", "SessionManager", "finish"),
         ("bt_robot.kge.learner", "ContinualLearner", "learn_session"),
         ("bt_robot.kge.learner", "ContinualLearner", "tail_probabilities"),
         ("bt_robot.kge.learner", "ContinualLearner", "predict_tails"),
         ("bt_robot.kb.knowledge_base", "KnowledgeBase", "record_observation"),
         ("bt_robot.kb.knowledge_base", "KnowledgeBase", "record_answer"),
         ("bt_robot.kb.knowledge_base", "KnowledgeBase", "known_tails"),
         ("bt_robot.kb.knowledge_base", "KnowledgeBase", "_select"),
         ("bt_robot.robot", "RobotRun", "_save_state"), ("bt_robot.robot", "Recorder", "__call__"),
         ("bt_robot.world.nav", "NavGrid", "plan"), ("bt_robot.world.base", "BaseWorld", "look"),
         ("bt_robot.world.base", "BaseWorld", "step"),
         ("bt_robot.tree.phases", None, "guess"), ("bt_robot.tree.phases", None, "observe"),
         ("bt_robot.tree.phases", None, "store_answer"), ("bt_robot.tree.phases", None, "choose_relation"),
         ("bt_robot.tree.believing", "Beliefs", "judge")]
acc, depth = {}, {}
def timed(mod, cls, name):
    owner = getattr(importlib.import_module(mod), cls) if cls else importlib.import_module(mod)
    f = getattr(owner, name); key = f"{cls + '.' if cls else ''}{name}"
    def w(*a, **k):
        d = depth.get(key, 0); depth[key] = d + 1
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            depth[key] = d
            if d == 0:
                c = acc.setdefault(key, [0.0, 0]); c[0] += time.perf_counter() - t; c[1] += 1
    setattr(owner, name, w)
    if not cls:  # modules that imported it by name
        for m in ("bt_robot.tree.interaction", "bt_robot.tree.phases"):
            mm = importlib.import_module(m)
            if getattr(mm, name, None) is f:
                setattr(mm, name, w)
for p in PARTS:
    timed(*p)
cfg = load_config(None, {"sessions": 2, "seed": 0})
cfg.world = {**cfg.world, "render": False}
with tempfile.TemporaryDirectory() as d:
    run = RobotRun(cfg, Path(d) / "run", log=lambda s: None).open()
    busy = [0.0, 0]
    tick = run.tick
    def t2():
        b = run.ctx.trainer.busy
        t = time.perf_counter()
        r = tick()
        if b:
            busy[0] += time.perf_counter() - t; busy[1] += 1
        return r
    run.tick = t2
    acc.clear()
    t0, c0 = time.perf_counter(), time.process_time()
    stats = run.run()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    run.close()
print(f"loop wall {wall:.3f} s, {stats['questions']} q, {60*stats['questions']/wall:.0f} q/min; the process's CPU over the loop (every thread) {cpu:.3f} s, "
      f"{60*stats['questions']/cpu:.0f} q per CPU min; ticks {stats['ticks']}, while the trainer was busy {busy[1]}")
for k, (v, n) in sorted(acc.items(), key=lambda x: -x[1][0]):
    print(f"  {k:32s} {v*1e3:8.1f} ms  {n:6d} calls  {100*v/wall:5.1f}% of the loop")
