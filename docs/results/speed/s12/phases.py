import time, sys
T0 = time.perf_counter()
import bt_robot.robot as R, bt_robot.report as REP
marks = []
def wrap(obj, name):
    f = getattr(obj, name)
    def w(*a, **k):
        t = time.perf_counter(); r = f(*a, **k); marks.append((name, time.perf_counter() - t)); return r
    setattr(obj, name, w)
for n in ("open", "run", "write_outputs", "close"):
    wrap(R.RobotRun, n)
import bt_robot.builders as B
for n in ("build_learner", "build_world", "build_exams", "open_kb", "build_context", "household_graph", "build_robot_tree", "build_household"):
    wrap(B, n); setattr(R, n, getattr(B, n))
wrap(R.RobotRun, "_train_prior"); wrap(REP, "plot")
from bt_robot.cli import main
t = time.perf_counter()
rc = main(sys.argv[1:])
end = time.perf_counter()
print(f"import cli+robot {t - T0:.3f}", file=sys.stderr)
for n, s in marks: print(f"{n:20s} {s:.3f}", file=sys.stderr)
print(f"main {end - t:.3f}", file=sys.stderr)
