"""Fault injection: kill a real `bt-robot run --no-render` with SIGKILL again and again, resume it
after each kill, and measure what its memory kept.

Each kill is aimed at one phase (taken in turn from a shuffled list, so every phase gets its
share), at a random moment inside it:

* ``startup``: a random time after the process started, before it prints its "run ..." line
  (imports, KB open, prior, model load): a random 5-95 % of the shortest start-up seen so far in
  this benchmark (1.5 s before any was seen), so the kill lands in start-up however fast it is;
* ``asking``: a random 0-40 ms after one of its question lines (the next question is being posed
  and answered: the simulated person takes 2-8 ticks);
* ``writing``: the moment the KB's RocksDB write-ahead log grows (a write just went in, before the
  line that reports it is printed);
* ``training``: a random 0-0.5 s after the line that brought the session's new facts to
  ``--facts-per-session`` (the worker is training);
* ``checkpointing``: the moment ``model/.session_<n>.tmp`` appears (a checkpoint is being saved).

After the last kill the run is resumed to its end and ``bt-robot check`` runs. Figures (want 0
for the first three):

* facts lost: facts the run's output said it stored (``stored=(h, r, t)``, printed only after the
  KB's write returned) that the KB does not hold at the end, and that the belief model did not
  retract (a retraction is written in the same atomic write as the answer that caused it, and the
  belief graph keeps the triple's row with status ``retracted``); measured against the printed
  lines, not against the KB's facts. Retracted facts are counted apart;
* facts doubled: facts printed as newly stored more than once, plus fact records the check finds
  doubled;
* answers merged: answer records the check finds holding two questions or answers;
* answers re-asked: yes/no questions about the same (head, relation, guess) stored more than once
  (an answer whose write a kill cut off is not stored, so its question can come again).

Usage: .venv/bin/python bench/bench_faults.py [--kills 20] [--seed 0] [--sessions 20] [--scene default] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

PHASES = ("startup", "asking", "writing", "training", "checkpointing")
STORED = re.compile(r"^\[s(\d+) q\d+\] .* -> (confirmed|corrected).* stored=\(([^,]+), ([^,]+), ([^)]+)\)\s*$")
QUESTION = re.compile(r"^\[s(\d+) q\d+\] ")
STARTED = re.compile(r"^run .*session (\d+) of (\d+)")
TRAINED = re.compile(r"^== session (\d+) trained")


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "bt_robot.cli", *args]


class Process:
    """One `bt-robot run` with its output read line by line in a thread."""

    def __init__(self, args: list[str], log) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        self.proc = subprocess.Popen(_cli(*args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        self.lines: queue.Queue = queue.Queue()
        self.t0 = time.monotonic()
        self.log = log
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.log.write(line)
            self.lines.put(line.rstrip("\n"))
        self.lines.put(None)

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait()


def _wal_size(kb: Path) -> int:
    try:
        return sum(p.stat().st_size for p in (kb / "oxigraph").glob("*.log"))
    except OSError:
        return -1


def _checkpoints(run_dir: Path) -> set[str]:
    return {p.name for p in (run_dir / "model").glob("session_*")}


def run_once(args: list[str], phase: str | None, state: dict, rng: random.Random, run_dir: Path, log,
             timeout: float = 120.0) -> dict:
    """Starts one process; kills it in ``phase`` (None: lets it finish). Returns what happened."""
    p = Process(args, log)
    started = False
    armed_at: float | None = None  # a kill time, once the phase's trigger was seen
    seen = state.setdefault("startup_seconds", [])
    startup_delay = rng.uniform(0.05, 0.95) * (min(seen) if seen else 1.5)
    asking_after = rng.randint(1, 4)
    questions = 0
    wal = None
    landed = None
    kb = run_dir / "kb"
    fps = state["facts_per_session"]
    checkpoints = _checkpoints(run_dir)
    while True:
        now = time.monotonic()
        try:
            while True:
                line = p.lines.get_nowait()
                if line is None:
                    p.proc.wait()
                    return {"phase": phase, "landed": "exited", "rc": p.proc.returncode, "seconds": now - p.t0}
                if STARTED.match(line):
                    if not started:
                        seen.append(now - p.t0)
                    started = True
                m = STORED.match(line)
                if m:
                    s, how, h, r, t = m.groups()
                    state["stored"].append((h, r, t, f"human-{how}"))
                    state["per_session"][int(s)] = state["per_session"].get(int(s), 0) + 1
                    if phase == "training" and armed_at is None and state["per_session"][int(s)] >= fps:
                        armed_at = now + rng.uniform(0.0, 0.5)
                if QUESTION.match(line):
                    questions += 1
                    state["answer_lines"] += 1
                    if phase == "asking" and armed_at is None and questions >= asking_after:
                        armed_at = now + rng.uniform(0.0, 0.04)
                if TRAINED.match(line) and landed is None and phase == "training":
                    landed = "after training"
        except queue.Empty:
            pass
        if phase == "startup" and armed_at is None:
            armed_at = p.t0 + startup_delay
        if phase == "writing" and started:
            size = _wal_size(kb)
            if wal is None:
                wal = size
            elif size != wal and armed_at is None:
                armed_at = now
        # a checkpoint being saved, or one saved since the last look (on a loaded machine the save
        # can come and go between two looks): killed now, as close to it as this loop gets
        if phase == "checkpointing" and armed_at is None and (any((run_dir / "model").glob(".session_*.tmp"))
                                                              or _checkpoints(run_dir) != checkpoints):
            armed_at = now
        if phase is not None and armed_at is None and now - p.t0 > timeout:
            armed_at = now
            landed = "fallback (trigger not seen)"
        if armed_at is not None and now >= armed_at:
            if landed is None:
                landed = phase if (phase != "startup" or not started) else "startup (after the run line)"
            p.kill()
            # what was printed before the kill still counts
            while True:
                try:
                    line = p.lines.get(timeout=2)
                except queue.Empty:
                    break
                if line is None:
                    break
                m = STORED.match(line)
                if m:
                    s, how, h, r, t = m.groups()
                    state["stored"].append((h, r, t, f"human-{how}"))
                    state["per_session"][int(s)] = state["per_session"].get(int(s), 0) + 1
                if QUESTION.match(line):
                    state["answer_lines"] += 1
            return {"phase": phase, "landed": landed, "rc": -9, "seconds": now - p.t0}
        time.sleep(0.001)


def check(run_dir: Path) -> dict:
    out = subprocess.run(_cli("check", str(run_dir), "--limit", "5"), capture_output=True, text=True, timeout=600)
    m = re.search(r"merged (\d+), provenance (\d+), doubled (\d+), sessions (\d+)", out.stdout)
    if not m:
        return {"rc": out.returncode, "text": out.stdout + out.stderr}
    merged, prov, doubled, sessions = map(int, m.groups())
    return {"rc": out.returncode, "merged": merged, "provenance": prov, "doubled": doubled, "sessions": sessions,
            "text": out.stdout}


def kb_figures(run_dir: Path) -> dict:
    import warnings

    from bt_robot.kb import KnowledgeBase

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with KnowledgeBase.open(run_dir / "kb", create=False, read_only=True) as kb:
            facts = set(kb.general_facts(sources=["human-confirmed", "human-corrected"]))
            retracted = {row.triple for row in kb.beliefs() if row.status == "retracted"}
            answers = kb.answers()
            session = kb.current_session
    asks = Counter((a.head, a.relation, a.tail) for a in answers if a.kind == "yes_no")
    return {"facts": facts, "retracted": retracted, "answers": len(answers), "re_asked": sum(n - 1 for n in asks.values() if n > 1),
            "session": session}


def bench(kills: int, seed: int, sessions: int, facts_per_session: int, run_dir: Path, log_path: Path,
          scene: str = "small") -> dict:
    rng = random.Random(seed)
    phases = []
    while len(phases) < kills:
        block = list(PHASES)
        rng.shuffle(block)
        phases += block
    phases = phases[:kills]
    state = {"stored": [], "per_session": {}, "answer_lines": 0, "facts_per_session": facts_per_session}
    first = ["run", "--no-render", "--scene", scene, "--sessions", str(sessions), "--facts-per-session",
             str(facts_per_session), "--seed", str(seed), "--run-dir", str(run_dir)]
    resume = ["run", "--resume", str(run_dir), "--no-render"]
    events = []
    checks = []
    t0 = time.monotonic()
    with log_path.open("w") as log:
        for i, phase in enumerate(phases):
            started_run = (run_dir / "config.toml").exists()
            ev = run_once(resume if started_run else first, phase, state, rng, run_dir, log)
            events.append(ev)
            print(f"kill {i + 1:2d}/{kills}: aimed at {phase:13s} landed {ev['landed']:28s} after "
                  f"{ev['seconds']:5.1f} s", flush=True)
            if ev["landed"] == "exited":
                print("  the run finished before this kill; no more kills", flush=True)
                break
            if (run_dir / "kb" / "FORMAT").exists():
                c = check(run_dir)
                checks.append(c)
                if c.get("merged") or c.get("doubled") or c.get("provenance"):
                    print("  " + c["text"].strip().replace("\n", "\n  "), flush=True)
        # to the end, without kills (a start-up kill may have left no run directory yet)
        final = run_once(resume if (run_dir / "config.toml").exists() else first, None, state, rng, run_dir, log,
                         timeout=1e9)
    wall = time.monotonic() - t0
    c = check(run_dir)
    kbf = kb_figures(run_dir)
    printed = Counter(state["stored"])  # (head, relation, tail, source): one record per source by design
    gone = {f[:3] for f in printed} - kbf["facts"]
    retracted = sorted(gone & kbf["retracted"])
    lost = sorted(gone - kbf["retracted"])
    doubled_log = sum(n - 1 for n in printed.values() if n > 1)
    return {
        "kills": len([e for e in events if e["rc"] == -9]),
        "landed": Counter(e["landed"] for e in events if e["rc"] == -9),
        "final_rc": final["rc"], "sessions_done": kbf["session"] - 1,
        "facts_printed": len({f[:3] for f in printed}), "facts_in_kb": len(kbf["facts"]),
        "facts_lost": len(lost), "lost": lost, "facts_retracted": len(retracted), "retracted": retracted,
        "facts_doubled": doubled_log + c.get("doubled", 0),
        "answers_merged": c.get("merged"), "provenance_problems": c.get("provenance"),
        "sessions_problems": c.get("sessions"),
        "worst_after_a_kill": {k: max((x.get(k) or 0) for x in checks) if checks else 0
                               for k in ("merged", "doubled", "provenance")},
        "answers_printed": state["answer_lines"], "answers_in_kb": kbf["answers"], "answers_re_asked": kbf["re_asked"],
        "check": c.get("text", "").strip(), "wall_seconds": round(wall, 1),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sessions", type=int, default=20)
    ap.add_argument("--facts-per-session", type=int, default=4)
    # the small scene has about 30 facts to teach: its run ends its sessions early, before 20 kills
    ap.add_argument("--scene", default="default", help="the scene (default: the apartment)")
    ap.add_argument("--keep", type=Path, help="keep the run directory here (default: a temporary one, removed)")
    ap.add_argument("--json", type=Path, help="also write the figures as JSON here")
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="bt-robot-faults-"))
    run_dir = a.keep or tmp / "run"
    if run_dir.exists():
        shutil.rmtree(run_dir)
    try:
        res = bench(a.kills, a.seed, a.sessions, a.facts_per_session, run_dir, tmp / "output.log", scene=a.scene)
    finally:
        if a.keep is None:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"\n{res['kills']} SIGKILLs ({', '.join(f'{k} {n}' for k, n in sorted(res['landed'].items()))}), "
          f"resumed after each; the run then finished with status {res['final_rc']} after session "
          f"{res['sessions_done']}; {res['wall_seconds']} s wall")
    print(f"facts lost      {res['facts_lost']}  (of {res['facts_printed']} printed as stored; KB holds {res['facts_in_kb']}; "
          f"{res['facts_retracted']} retracted by the belief model)")
    print(f"facts doubled   {res['facts_doubled']}")
    print(f"answers merged  {res['answers_merged']}  (provenance problems {res['provenance_problems']}, "
          f"sessions/checkpoint problems {res['sessions_problems']})")
    print(f"worst right after a kill: {res['worst_after_a_kill']}")
    print(f"answers re-asked {res['answers_re_asked']}  ({res['answers_printed']} answers printed, {res['answers_in_kb']} in the KB)")
    print(res["check"])
    if res["lost"]:
        print("lost:", res["lost"])
    if a.json:
        a.json.write_text(json.dumps({k: (dict(v) if isinstance(v, Counter) else v) for k, v in res.items()},
                                     indent=1, default=str))
    whole = not (res["facts_lost"] or res["facts_doubled"] or res["answers_merged"] or res["provenance_problems"]
                 or res["sessions_problems"])
    return 0 if whole and res["final_rc"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
