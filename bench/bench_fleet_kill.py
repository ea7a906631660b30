"""A fleet whose server is killed (kill -9) mid-run: facts lost and doubled, time on journals.

Runs ``bt-robot fleet --homes H --serve --sessions S --no-render``. When every home has finished
session KILL_AFTER (its sessions.jsonl has a line for it), the homes are about to share that
session's facts: the server is killed then, and the fleet restarts it RESTART_DELAY seconds later,
so the sharing meets a server that is away. Then :func:`bt_robot.fleet.audit.audit` counts what
was lost, doubled or extra. Not a test: prints figures.

    .venv/bin/python bench/bench_fleet_kill.py                         # 4 homes x 3 sessions
    .venv/bin/python bench/bench_fleet_kill.py --homes 2 --sessions 2 --kill-after 1
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def lines(path: Path) -> int:
    try:
        return sum(1 for line in path.read_text().splitlines() if line.strip())
    except OSError:
        return 0


def main() -> None:
    from bt_robot.fleet.audit import audit

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--homes", type=int, default=4)
    ap.add_argument("--sessions", type=int, default=3)
    ap.add_argument("--kill-after", type=int, default=2, help="kill when every home has finished this session")
    ap.add_argument("--restart-delay", type=float, default=5.0)
    ap.add_argument("--run-dir", type=Path)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    d = args.run_dir or Path(tempfile.mkdtemp(prefix="fleet-kill-")) / "fleet"
    cmd = [sys.executable, "-m", "bt_robot.cli", "fleet", "--homes", str(args.homes), "--serve", "--sessions",
           str(args.sessions), "--no-render", "--run-dir", str(d), "--restart-delay", str(args.restart_delay)]
    print("$", " ".join(cmd[2:]), flush=True)
    log = open(d.parent / "fleet.out", "w") if d.parent.exists() else None
    proc = subprocess.Popen(cmd, stdout=log or subprocess.DEVNULL, stderr=subprocess.STDOUT)
    killed_at = None
    while proc.poll() is None:
        # sessions.jsonl: one line for the prior (session 0), then one per session finished
        if killed_at is None and all(lines(d / f"home_{i}" / "sessions.jsonl") >= args.kill_after + 1
                                     for i in range(args.homes)):
            pid = json.loads((d / "server.json").read_text())["pid"]
            os.kill(pid, signal.SIGKILL)
            killed_at = time.monotonic()
            print(f"killed oxigraph serve (pid {pid}) once every home had finished session {args.kill_after}", flush=True)
        time.sleep(0.05)
    if proc.returncode != 0:
        raise SystemExit(f"the fleet exited with {proc.returncode}; see {d.parent / 'fleet.out'}")
    summary = json.loads((d / "summary.json").read_text())
    result = audit(d)
    print(f"server restarts {summary['server_restarts']}, down {summary['server_down_seconds']} s; fleet wall "
          f"{summary['wall_seconds']} s")
    for home, w in summary["writers"].items():
        print(f"  {home}: sent {w['sent']}, journalled {w['journalled']}, replayed {w['replayed']}, race repairs "
              f"{w['repairs']}, ran on its journal {w['down_seconds']:.2f} s")
    print(f"confirmed facts (distinct) {result['confirmed_distinct']} ({result['confirmed_in_several_homes']} in several "
          f"homes); shared records {result['shared_records']}; lost {len(result['lost'])}, doubled "
          f"{len(result['doubled'])}, extra {len(result['extra'])}; contributions {result['contributions']} of "
          f"{result['contributions_expected']}; observations on the server {result['observations_on_server']}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"summary": summary, "audit": result}, indent=1, default=str) + "\n")


if __name__ == "__main__":
    main()
