"""Benchmark: what creating a learner costs a process, against ``import torch`` in the same run.

Each figure is a fresh interpreter (``--repeats`` of each, alternating): ``import torch``
alone, then ``import bt_robot.kge`` and ``ContinualLearner(KGEConfig())`` (model and
optimiser), and whether ``torch._dynamo`` got imported.

    .venv/bin/python bench/bench_kge_startup.py [--repeats 3]

The child interpreters run in the current directory, so they import the ``bt_robot`` found
there (run it from the checkout to be measured).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

PEER = "import time; t = time.perf_counter(); import torch; print(time.perf_counter() - t)"
OURS = ("import json, sys, time; t0 = time.perf_counter(); from bt_robot.kge import ContinualLearner, KGEConfig; "
        "t1 = time.perf_counter(); ContinualLearner(KGEConfig()); t2 = time.perf_counter(); "
        "print(json.dumps([t1 - t0, t2 - t1, 'torch._dynamo' in sys.modules]))")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    for _ in range(args.repeats):
        torch_s = float(subprocess.run([sys.executable, "-c", PEER], capture_output=True, text=True, check=True).stdout)
        imp, make, dynamo = json.loads(subprocess.run([sys.executable, "-c", OURS], capture_output=True, text=True,
                                                      check=True).stdout)
        print(f"import torch {torch_s:.2f} s | import bt_robot.kge {imp:.2f} s ({imp / torch_s:.2f}x import torch), "
              f"ContinualLearner(KGEConfig()) {make:.3f} s | torch._dynamo imported: {dynamo}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
