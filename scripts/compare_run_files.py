"""Compares two run directories file by file, less what timing decides, for a speed-up's check.

    python scripts/compare_run_files.py A B          compare run dirs A and B
    python scripts/compare_run_files.py --make D     make a seeded run in D (run --no-render --seed 0
                                                     --sessions 2) whose training ends within the
                                                     tick that starts it

facts.jsonl, qa.jsonl and beliefs.jsonl are compared as they are (timing-free); tree.jsonl and
robot.jsonl as the view reads them (bt_robot.viz.run_dir: so a file of whole lines, format 1, and
one of changes, format 2, compare by what they hold), the snapshots less ``tick_hz``, ``tick_ms``
and the nodes' random ids (numbered by first appearance); sessions.jsonl less ``train_seconds``,
and state.json. In an ordinary run the ticks while the
worker trains depend on how fast it trains, so tree.jsonl, robot.jsonl and state.json's ``ticks``
differ between two runs of the same code after the first training; ``--make`` joins the worker's
thread in ``TrainingWorker.start`` so that they do not. Prints one line a file, then OK or
DIFFERENT; exits 1 when different.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

TIMING = {"tick_hz", "tick_ms", "train_seconds"}
FILES = ("facts.jsonl", "qa.jsonl", "beliefs.jsonl", "robot.jsonl", "tree.jsonl", "sessions.jsonl")


def _norm(obj, ids: dict):
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            if k in TIMING:
                continue
            if k in ("id", "parent") and isinstance(v, str):
                v = ids.setdefault(v, len(ids))
            out[k] = _norm(v, ids)
        return out
    if isinstance(obj, list):
        return [_norm(x, ids) for x in obj]
    return obj


READ = ("tree.jsonl", "robot.jsonl")  # compared as read back, not line by line


def _rows(d: str, f: str) -> list:
    if f not in READ:
        return [_norm(json.loads(line), {}) for line in Path(d, f).read_text().splitlines()]
    import dataclasses

    from bt_robot.viz.run_dir import _jsonl, _robot_path, _trees

    path = Path(d, f)
    if f == "robot.jsonl":
        return [dataclasses.asdict(r) for r in _robot_path(_jsonl(path), path)]
    ids: dict = {}
    return [_norm(json.loads(json.dumps(dataclasses.asdict(s))), ids) for s in _trees(_jsonl(path), path)]


def compare(a: str, b: str) -> bool:
    """Prints how run dirs ``a`` and ``b`` compare, file by file; whether they are the same."""
    ok = True
    for f in FILES:
        rows = [_rows(d, f) for d in (a, b)]
        if rows[0] == rows[1]:
            print(f"same {f} ({len(rows[0])} {'records' if f in READ else 'lines'}, less timing)")
            continue
        ok = False
        first = next((i for i, (x, y) in enumerate(zip(*rows)) if x != y), min(map(len, rows)))
        print(f"DIFF {f}: {len(rows[0])} and {len(rows[1])} lines, the first difference at line {first + 1}")
    same = json.loads(Path(a, "state.json").read_text()) == json.loads(Path(b, "state.json").read_text())
    print("same state.json" if same else "DIFF state.json")
    ok = ok and same
    print("OK" if ok else "DIFFERENT")
    return ok


def make(run_dir: str) -> int:
    """The seeded run in ``run_dir``, its training done within the tick that starts it; its exit code."""
    from bt_robot.cli import main
    from bt_robot.tree import training

    start = training.TrainingWorker.start

    def start_and_finish(self, job):
        start(self, job)
        self._thread.join()

    training.TrainingWorker.start = start_and_finish  # type: ignore[method-assign]
    return main(["run", "--no-render", "--seed", "0", "--sessions", "2", "--run-dir", run_dir])


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--make":
        sys.exit(make(sys.argv[2]))
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(0 if compare(sys.argv[1], sys.argv[2]) else 1)
