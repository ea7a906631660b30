"""The robot's long run for real: SAPIEN world, Oxigraph KB, ANALOGY training, simulated human."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from bt_robot.config import load_config
from bt_robot.kb import KnowledgeBase
from bt_robot.robot import run_robot

pytestmark = [pytest.mark.slow, pytest.mark.sim]

SMALL = {"scene": "small", "sessions": 2, "facts_per_session": 5, "seed": 3}  # 5: time to see the late vase
STORED = re.compile(r"stored=\(([^,]+), ([^,]+), ([^)]+)\)")


def test_two_short_sessions_store_facts_with_provenance_and_write_a_report(tmp_path):
    run_dir = tmp_path / "run"
    said = []
    stats = run_robot(load_config(None, SMALL), run_dir, log=said.append)
    assert stats["done"]
    assert any("session 2: new in the home: vase_1" in s for s in said)  # the small scene's late arrival
    with KnowledgeBase.open(run_dir / "kb") as kb:
        seen = kb.history("vase_1")
        assert seen and min(s.session for s in seen) == 2  # seen, and not before it came
        human = kb.general_facts(sources=["human-confirmed", "human-corrected"])
        assert kb.count_facts(source="human-confirmed") + kb.count_facts(source="human-corrected") >= 2 * 5
        fact = kb.facts_about(human[0][0])
        prov = [f for f in fact if f.source.startswith("human")][0]
        assert prov.person == "simulated" and prov.session in (1, 2) and prov.time is not None
        assert prov.question_id
        assert kb.current_session == 3
        assert kb.count_facts(source="prior") == 786  # the default prior: half of THOR_U's training split
    records = [json.loads(line) for line in (run_dir / "sessions.jsonl").read_text().splitlines()]
    assert [r["session"] for r in records] == [0, 1, 2]
    assert all(0.0 <= r["thor_u_test"]["mrr"] <= 1.0 for r in records)
    assert records[0]["thor_u_test"]["mrr"] > 0.4  # the prior was learnt (about 0.53 on the general exam)
    report = (run_dir / "report.md").read_text()
    assert re.search(r"\| 2 \| \d+ \| \d+ / \d+ \| ([0-9.]+|–) \|", report), report  # –: no yes/no guess that session
    assert (run_dir / "plots" / "sessions.png").stat().st_size > 5000
    qa = [json.loads(line) for line in (run_dir / "qa.jsonl").read_text().splitlines()]
    assert qa and all(q["question"] for q in qa)


def _cli(*args):
    return [sys.executable, "-m", "bt_robot.cli", *args]


def test_killed_run_resumes_with_nothing_lost_and_nothing_twice(tmp_path):
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        # the ray-cast world: a kill and a resume touch the KB, the model and state.json, not the
        # renderer (the rendered run end to end is the test above)
        _cli("run", "--no-render", "--run-dir", str(run_dir), "--scene", "small", "--sessions", "2",
             "--facts-per-session", "5", "--seed", "5"),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    confirmed = []
    deadline = time.time() + 240
    for line in proc.stdout:
        m = STORED.search(line)
        if m:
            confirmed.append(m.groups())
        if len(confirmed) >= 7 or time.time() > deadline:  # mid-way through session 2
            break
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(confirmed) >= 7
    from bt_robot.kb.lock import StaleLockWarning

    with pytest.warns(StaleLockWarning), KnowledgeBase.open(run_dir / "kb") as kb:  # the dead owner's lock is taken over
        stored = set(kb.general_facts(sources=["human-confirmed", "human-corrected"]))
    assert set(confirmed) <= stored
    out = subprocess.run(_cli("run", "--resume", str(run_dir), "--no-render"), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    with KnowledgeBase.open(run_dir / "kb") as kb:
        after = kb.general_facts(sources=["human-confirmed", "human-corrected"])
        answers = kb.answers()
        assert kb.current_session == 3
    assert set(confirmed) <= set(after)
    assert len(after) == len(set(after)), "a fact stored twice"
    ids = [a.question_id for a in answers]
    assert len(ids) == len(set(ids)), "an answer stored twice"
    records = [json.loads(line) for line in (run_dir / "sessions.jsonl").read_text().splitlines()]
    assert sorted({r["session"] for r in records}) == [0, 1, 2]
    # the resumed session is measured whole: its guesses' verdicts are counted for the questions
    # asked before the kill too (at most the one in flight when it came is lost)
    (s2,) = [r for r in records if r["session"] == 2]
    assert s2["yes_no_questions"] - 1 <= sum(s2["guess_sources"].values()) <= s2["yes_no_questions"]
    assert s2["questions"] == sum(1 for a in answers if a.session == 2)  # every row of qa.jsonl
