"""`bt-robot run ARGS` with, at the first tick (before bt_robot.startup.start_up_over freezes what
start-up made), a full collection counted: the objects start-up left in cycles (which the freeze
keeps instead), how long collecting them takes, how many objects the collector tracks, the peak
RSS so far. Prints to stderr."""
import gc
import os
import resource
import sys
import time

import bt_robot.startup as S

over = S.start_up_over


def counted() -> None:
    t = time.perf_counter()
    found = gc.collect()
    took = time.perf_counter() - t
    print(f"at the first tick: a full collection finds {found} unreachable objects in {took * 1000:.0f} ms; "
          f"the collector tracks {len(gc.get_objects())}; peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB",
          file=sys.stderr)
    over()


S.start_up_over = counted
import bt_robot.robot  # noqa: E402,F401 - robot.run imports start_up_over from the module at call time

from bt_robot.cli import main  # noqa: E402

rc = main(sys.argv[1:])
sys.stderr.flush()
os._exit(rc)
