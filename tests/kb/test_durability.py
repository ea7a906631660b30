"""A writer process is SIGKILLed at random moments; every write it confirmed is there after
reopening, and nothing is half-written."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from bt_robot.kb import KnowledgeBase

WRITER = Path(__file__).with_name("durability_writer.py")
ROOT = Path(__file__).resolve().parents[2]

FACT_PARTS = """SELECT ?f (COUNT(DISTINCT ?p) AS ?n) WHERE { GRAPH ?g { ?f a bt:Fact ; ?p ?o } } GROUP BY ?f"""
OBS_PARTS = """SELECT ?o (COUNT(DISTINCT ?p) AS ?n) WHERE { GRAPH ?g { ?o a sosa:Observation ; ?p ?v } } GROUP BY ?o"""
CURRENT_PARTS = """SELECT ?i (COUNT(DISTINCT ?p) AS ?n) WHERE { GRAPH g:current { ?i ?p ?v } } GROUP BY ?i"""
QUESTIONS = """SELECT ?id ?f WHERE { GRAPH ?g { ?q a bt:Question ; bt:questionId ?id ; bt:produced ?f } }"""
FACT_NODES = """SELECT ?f WHERE { GRAPH ?g { ?f a bt:Fact } }"""


def run_and_kill(directory: Path, start: int, rng: random.Random) -> list[int]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONWARNINGS="ignore")
    errors = directory.parent / "writer.err"
    with errors.open("w") as err:
        proc = subprocess.Popen([sys.executable, str(WRITER), str(directory), str(start)], stdout=subprocess.PIPE,
                                stderr=err, text=True, env=env, cwd=ROOT)
    assert proc.stdout.readline().strip() == "ready", errors.read_text()
    time.sleep(rng.uniform(0.05, 0.8))  # the writer's output waits in the pipe
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    buffer = proc.stdout.read()  # through the same buffer readline used
    proc.stdout.close()
    confirmed = []
    for line in buffer.splitlines():
        if line.startswith("confirmed "):
            confirmed.append(int(line.split()[1]))
    assert proc.returncode == -signal.SIGKILL
    return confirmed


def check(directory: Path, confirmed: set[int], before: set[int]) -> set[int]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the stale lock of the killed writer
        kb = KnowledgeBase.open(directory, create=False)
    with kb:
        facts = {h.removesuffix(".o").removeprefix("thing") for h, _, _ in kb.general_facts()}
        seen = {s.instance.removeprefix("thing_") for s in kb.instances()}
        present = {int(x) for x in facts | seen}
        # every confirmed write is there
        missing = {i for i in confirmed if i not in present}
        assert not missing, f"confirmed but lost: {sorted(missing)}"
        # at most the one write in flight when killed is there unconfirmed
        assert len(present - confirmed - before) <= 1, (sorted(present - confirmed - before), max(confirmed))
        # nothing half-written: every node has all its parts
        assert {int(n) for _, n in kb.query(FACT_PARTS).rows} <= {8, 9}  # 9 with a question id
        for _, n in kb.query(OBS_PARTS).rows:
            assert int(n) == 21
        for _, n in kb.query(CURRENT_PARTS).rows:
            assert int(n) == 15
        facts_nodes = {str(f) for (f,) in kb.query(FACT_NODES).rows}
        for qid, f in kb.query(QUESTIONS).rows:
            assert str(f) in facts_nodes, f"question {qid} without its fact"
        return present


@pytest.mark.slow
def test_confirmed_writes_survive_sigkill(tmp_path):
    rng = random.Random(7)
    directory = tmp_path / "kb"
    confirmed: set[int] = set()
    present: set[int] = set()
    start = 0
    for _ in range(6):
        confirmed |= set(run_and_kill(directory, start, rng))
        present = check(directory, confirmed, present)
        start = max(present | confirmed | {start}) + 1
    assert len(confirmed) > 20  # the writer did get to write between kills


def test_a_closed_store_keeps_its_writes_in_table_files_not_only_in_its_log(tmp_path, monkeypatch):
    # a closed KB whose log has grown is flushed, so a later read-only open (which cannot flush) need not replay it
    from bt_robot.kb import Fact
    from bt_robot.kb import store as backends
    from bt_robot.ontology import default_ontology

    monkeypatch.setattr(backends, "FLUSH_LOG_BYTES", 10_000)  # this test's small log counts as a long run's
    kb = KnowledgeBase.open(tmp_path / "kb", default_ontology())
    kb.begin_session(1)
    objects = sorted(e.key for e in default_ontology().entities.values() if e.key.endswith(".o"))
    for i, head in enumerate(objects * 3):
        kb.add_fact(Fact(head, "ObjInRoom", ["kitchen.r", "bedroom.r", "bathroom.r"][i // len(objects)],
                         "human-confirmed", session=1))
    kb.close()
    store = tmp_path / "kb" / "oxigraph"
    tables = sum(p.stat().st_size for p in store.glob("*.sst"))
    assert tables > 20_000, sorted((p.name, p.stat().st_size) for p in store.iterdir())
    with KnowledgeBase.open(tmp_path / "kb", default_ontology(), read_only=True) as again:
        assert len([t for t in again.general_facts() if t[1] == "ObjInRoom" and t[0] in objects]) >= len(objects)


def test_a_short_runs_small_log_is_left_to_be_replayed(tmp_path):
    from bt_robot.kb import Fact
    from bt_robot.kb import store as backends
    from bt_robot.ontology import default_ontology

    kb = KnowledgeBase.open(tmp_path / "kb", default_ontology())
    kb.begin_session(1)
    kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", session=1))
    kb.close()
    store = tmp_path / "kb" / "oxigraph"
    assert backends._log_bytes(store) < backends.FLUSH_LOG_BYTES
    assert sum(p.stat().st_size for p in store.glob("*.sst")) < 5_000  # no flush: the few writes are in the log only
    with KnowledgeBase.open(tmp_path / "kb", default_ontology(), read_only=True) as again:
        assert ("mug.o", "ObjInRoom", "kitchen.r") in set(again.general_facts())
