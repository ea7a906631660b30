"""Cumulative time of Recorder.__call__ (the recording) and RobotRun.run (the tick loop) in a cProfile
of a run, and of the recording's parts.

    python -m cProfile -o P.prof -m bt_robot.cli run --no-render --seed 0 --sessions 2 --run-dir D
    python profile_recorder.py P.prof
"""

import pstats
import sys

st = pstats.Stats(sys.argv[1])
rows = {}
for (file, line, func), (cc, nc, tt, ct, callers) in st.stats.items():
    rows.setdefault(func, []).append((file, nc, ct))


def cum(func: str, file_part: str) -> tuple[int, float]:
    hits = [(nc, ct) for file, nc, ct in rows.get(func, []) if file_part in file]
    return (sum(h[0] for h in hits), sum(h[1] for h in hits))


loop = cum("run", "bt_robot/robot.py")
rec = cum("__call__", "bt_robot/robot.py")
print(f"{sys.argv[1]}: RobotRun.run {loop[1]:.3f} s cumulative; Recorder.__call__ {rec[0]} calls, {rec[1]:.3f} s "
      f"cumulative, {100 * rec[1] / loop[1]:.1f} % of the loop")
for func, part in (("line", "bt_robot/tree/snapshot.py"), ("line", "bt_robot/run_log.py"), ("_board", "snapshot.py"),
                   ("dumps", "json/__init__.py"), ("_robot_state", "bt_robot/robot.py")):
    n, t = cum(func, part)
    if n:
        print(f"    {part}:{func}: {n} calls, {t:.3f} s cumulative")
