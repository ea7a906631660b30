"""A `bt-robot ARGS` process with parts of its start-up timed (perf_counter, summed over calls; the
parts nest: a part's time includes those called inside it). Prints to stderr."""
import sys
import time

T0 = time.perf_counter()
import bt_robot.builders as B  # noqa: E402
import bt_robot.cli as C  # noqa: E402
import bt_robot.kb.knowledge_base as K  # noqa: E402
import bt_robot.prior_cache as PC  # noqa: E402
import bt_robot.report as REP  # noqa: E402
import bt_robot.robot as R  # noqa: E402

T1 = time.perf_counter()
acc: dict[str, list[float]] = {}


def wrap(obj, name, label=None):
    f = getattr(obj, name)
    label = label or f"{getattr(obj, '__name__', obj)}.{name}"

    def w(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            acc.setdefault(label, []).append(time.perf_counter() - t)
    setattr(obj, name, w)


for n in ("open", "run", "write_outputs", "close", "_train_prior"):
    wrap(R.RobotRun, n, f"RobotRun.{n}")
for n in ("build_learner", "build_world", "build_exams", "open_kb", "build_context", "household_graph",
          "build_robot_tree", "checked_settings"):
    wrap(B, n)
    if hasattr(R, n):
        setattr(R, n, getattr(B, n))
for n in ("add_prior", "fact_rows", "general_facts", "answers", "beliefs"):
    wrap(K.KnowledgeBase, n, f"KnowledgeBase.{n}")
wrap(PC, "key")
wrap(PC, "load")
wrap(REP, "plot")
wrap(C, "build_parser")
rc = C.main(sys.argv[1:])
end = time.perf_counter()
print(f"imports of cli, robot, builders, kb, report: {T1 - T0:.3f} s; main {end - T1:.3f} s", file=sys.stderr)
for k, v in acc.items():
    print(f"  {k:36s} {sum(v):.3f} s ({len(v)} calls)", file=sys.stderr)
