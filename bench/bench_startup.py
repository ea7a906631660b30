"""Benchmark of start-up: each command as a whole process, against ``python -c 'import torch'``.

Prints measured figures only (no asserts). Each command is started ``--repeat`` times, in turn
with the peer (``import torch`` in a fresh interpreter), after one warm-up of each; the wall and
CPU seconds of each process (CPU from the OS's accounting of the finished child) and the ratio
to the peer, pair by pair, are printed as medians:

- ``bt-robot --help``;
- ``bt-robot run --no-render --max-ticks 1`` (a new run directory each time: KB, prior, session 0
  training and one tick; its start-up is most of it);
- ``bt-robot sparql``, and ``bt-robot ask`` a question answered from experience ("where is the
  mug?") and one the model answers ("where are mugs usually?"), on the warm-up's run (400 ticks);
- ``bt-robot train`` on THOR_U for 1 epoch (``--epochs 1``).

The run's session 0 is read from the prior cache (bt_robot.prior_cache) once the warm-up has
trained it, as in any later run of the same settings; ``BT_ROBOT_PRIOR_CACHE=0`` measures every
run training it. ``--only TEXT`` measures the commands whose label holds TEXT.

The run has two rows: the whole process (its report written after the tick included), and the
process's start to the tree's first tick, read from the run's own debug line (``--log-level
debug``: "first tick: S s after the process started", bt_robot.startup; the process's start as
the kernel counts it, to its 10 ms clock tick), each against ``import torch``'s whole process in
the same pairs. The ratios are printed as the median and, in brackets, the least and the most.

The commands run with bytecode writing on (``PYTHONDONTWRITEBYTECODE`` is removed from their
environment), as after an install: where it is set and the package has no ``__pycache__``,
every run compiles the package's modules again (about 0.2 s of a run).

    .venv/bin/python bench/bench_startup.py [--repeat 3] [--only run]
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PEER = [sys.executable, "-c", "import torch"]


ENV: dict[str, str] = {}  # the commands' environment: this one's, bytecode writing on (main() fills it)
FIRST_TICK = re.compile(r"first tick: (\d+\.\d+) s after the process started")


def timed(cmd: list[str], first_tick: bool = False) -> tuple[float, float, int, float | None]:
    """Wall seconds, CPU seconds (user + system of the child) and exit code of one process, and
    (``first_tick``) the seconds from its start to its first tick that it logged on stderr."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    err = subprocess.PIPE if first_tick else subprocess.DEVNULL
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=ROOT, env=ENV)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    tick = None
    if first_tick:
        m = FIRST_TICK.search(proc.stderr.decode(errors="replace"))
        tick = float(m.group(1)) if m else None
    return wall, cpu, proc.returncode, tick


def spread(values: list[float]) -> str:
    """'median (least-most)' of ratios."""
    return f"{statistics.median(values):5.2f}x ({min(values):.2f}-{max(values):.2f})"


def bt(*args: str) -> list[str]:
    """A ``bt-robot`` command line with this interpreter."""
    return [sys.executable, "-m", "bt_robot.cli", *args]


ONLY = ""


def compare(label: str, make_cmd, repeat: int, first_tick: bool = False) -> None:
    """Runs ``make_cmd(i)`` and the peer in turn ``repeat`` times (after a warm-up) and prints medians
    (``first_tick``: a second row, the process's start to its first tick against the peer's wall)."""
    if ONLY not in label:
        return
    timed(make_cmd(-1))
    timed(PEER)
    rows = []
    for i in range(repeat):
        a = timed(make_cmd(i), first_tick)
        b = timed(PEER)
        rows.append((a, b))
    wall = statistics.median(a[0] for a, _ in rows)
    cpu = statistics.median(a[1] for a, _ in rows)
    pwall = statistics.median(b[0] for _, b in rows)
    rwall = spread([a[0] / b[0] for a, b in rows])
    rcpu = spread([a[1] / max(b[1], 1e-9) for a, b in rows])
    codes = sorted({a[2] for a, _ in rows})
    note = " (3: stopped at --max-ticks, as asked)" if 3 in codes else ""
    print(f"{label:50s} wall {wall:6.2f} s  cpu {cpu:6.2f} s | import torch wall {pwall:5.2f} s | "
          f"ratio wall {rwall} cpu {rcpu} | exit {codes}{note}")
    if first_tick:
        ticks = [(a[3], b[0]) for a, b in rows if a[3] is not None]
        if len(ticks) < len(rows):
            print(f"{'':50s} {len(rows) - len(ticks)} of {len(rows)} runs logged no first tick")
        if ticks:
            print(f"{'  ... its start to the first tick':50s} wall {statistics.median(t for t, _ in ticks):6.2f} s "
                  f"{'':13s} | import torch wall {statistics.median(p for _, p in ticks):5.2f} s | "
                  f"ratio wall {spread([t / p for t, p in ticks])}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", default="", help="measure only the commands whose label holds this text")
    args = ap.parse_args()
    global ONLY
    ONLY = args.only
    os.environ.setdefault("PYTHONPATH", str(ROOT))
    ENV.update((k, v) for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE")
    thor = ROOT / "data" / "thor_u"
    with tempfile.TemporaryDirectory() as tmp:
        runs = Path(tmp)
        print(f"{args.repeat} runs of each, in turn with `{' '.join(PEER[:2])} 'import torch'`; medians, ratios "
              "pair by pair: median (least-most); the run with --log-level debug (one line: its first tick)")
        compare("bt-robot --help", lambda i: bt("--help"), args.repeat)
        # the warm-up run goes on to tick 400 (it has looked around by then): sparql and ask read it
        cache = "prior cache off" if os.environ.get("BT_ROBOT_PRIOR_CACHE") == "0" else "prior cache warm"
        compare(f"bt-robot run --no-render --max-ticks 1 ({cache})",
                lambda i: bt("--log-level", "debug", "run", "--no-render", "--max-ticks", "400" if i < 0 else "1",
                             "--sessions", "1", "--run-dir", str(runs / f"run{i + 1}")), args.repeat, first_tick=True)
        run = str(runs / "run0")
        if not (runs / "run0").exists() and any(ONLY in w for w in ("bt-robot sparql", "bt-robot ask")):
            # the run's row was left out (--only): its warm-up run is made all the same
            timed(bt("run", "--no-render", "--max-ticks", "400", "--sessions", "1", "--run-dir", run))
        compare("bt-robot sparql (count the triples)",
                lambda i: bt("sparql", run, "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }"), args.repeat)
        compare('bt-robot ask "where is the mug?" (experience)',
                lambda i: bt("ask", "--run", run, "where is the mug?"), args.repeat)
        compare('bt-robot ask "where are mugs usually?" (model)',
                lambda i: bt("ask", "--run", run, "where are mugs usually?"), args.repeat)
        compare("bt-robot train (THOR_U, 1 epoch)",
                lambda i: bt("train", "--train", str(thor / "train.tsv"), "--valid", str(thor / "valid.tsv"),
                             "--test", str(thor / "test.tsv"), "--unseen", "skip", "--epochs", "1", "--quiet"), args.repeat)


if __name__ == "__main__":
    main()
