"""`bt-robot ARGS` in this process with the cyclic garbage collector's passes timed (gc.callbacks):
seconds and passes by generation, and the start of each pass of generation 1 or 2 that took over 3 ms
with the bt_robot/matplotlib/torch frames it ran under. Prints to stderr; ends with os._exit as the
command does."""
import gc
import os
import sys
import time
import traceback

T0 = time.perf_counter()
acc = {0: 0.0, 1: 0.0, 2: 0.0}
n = {0: 0, 1: 0, 2: 0}
started = [0.0]
big = []


def cb(phase, info):
    if phase == "start":
        started[0] = time.perf_counter()
        return
    d = time.perf_counter() - started[0]
    g = info["generation"]
    acc[g] += d
    n[g] += 1
    if g >= 1 and d > 0.003:
        where = [f"{os.path.basename(f.filename)}:{f.name}" for f in traceback.extract_stack()
                 if any(s in f.filename for s in ("bt_robot", "matplotlib", "torch"))]
        big.append(f"  at {started[0] - T0:.3f} s gen {g} {d * 1000:.1f} ms, {info['collected']} collected | "
                   + " > ".join(where[-4:]))


gc.callbacks.append(cb)
from bt_robot.cli import main  # noqa: E402

rc = main(sys.argv[1:])
print(f"main ended at {time.perf_counter() - T0:.3f} s; collector passes: "
      + ", ".join(f"gen {g}: {n[g]} in {acc[g]:.3f} s" for g in acc) + f"; total {sum(acc.values()):.3f} s", file=sys.stderr)
print("\n".join(big), file=sys.stderr)
sys.stderr.flush()
os._exit(rc)
