"""Writes to a real ``oxigraph serve`` shared by several robots: one guarded update each,
idempotent, and race-free between writer processes (bt_robot.kb.remote)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
from rdflib import URIRef

from bt_robot.kb import QA, Fact, KnowledgeBase
from bt_robot.kb.remote import CLAIMS_GRAPH, SparqlHttp, render_guarded
from bt_robot.kb.store import RemoteBackend
from bt_robot.kb.terms import fact_iri
from bt_robot.ontology import default_ontology

from .conftest import T0
from .oxigraph_server import OxigraphServer, oxigraph_cli

WRITER = Path(__file__).with_name("fleet_writer.py")
pytestmark = pytest.mark.skipif(oxigraph_cli() is None, reason="the oxigraph CLI (pip install oxigraph) is missing")

PREFIX = "PREFIX bt: <https://w3id.org/bt-robot/ns#> PREFIX prov: <http://www.w3.org/ns/prov#> "


@pytest.fixture
def server(tmp_path):
    srv = OxigraphServer(tmp_path / "oxigraph").start()
    yield srv
    srv.stop()


def http(srv: OxigraphServer) -> SparqlHttp:
    return SparqlHttp(srv.url, srv.url.replace("/query", "/update"))


def rows(srv: OxigraphServer, text: str) -> list[dict]:
    return http(srv).select(PREFIX + text)


def per_fact_counts(srv: OxigraphServer) -> dict[str, Counter]:
    """For each fact node: how many graphs type it, and how many values each provenance property has."""
    out: dict[str, Counter] = {}
    for prop in ("bt:session", "bt:questionId", "prov:generatedAtTime", "prov:wasAttributedTo", "bt:head"):
        for row in rows(srv, f"SELECT ?f (COUNT(DISTINCT ?v) AS ?n) WHERE {{ GRAPH ?g {{ ?f a bt:Fact ; {prop} ?v }} }} "
                             "GROUP BY ?f"):
            out.setdefault(str(row["f"]), Counter())[prop] = int(row["n"])
    for row in rows(srv, "SELECT ?f (COUNT(DISTINCT ?g) AS ?n) WHERE { GRAPH ?g { ?f a bt:Fact } } GROUP BY ?f"):
        out[str(row["f"])]["graphs"] = int(row["n"])
    for row in rows(srv, f"SELECT ?f (COUNT(?c) AS ?n) WHERE {{ GRAPH {CLAIMS_GRAPH.n3()} {{ ?c bt:claimOf ?f }} }} "
                         "GROUP BY ?f"):
        out.setdefault(str(row["f"]), Counter())["claims"] = int(row["n"])
    return out


def links(srv: OxigraphServer) -> dict[str, list[tuple[str, str]]]:
    """question id -> [(link, fact node)] for every bt:produced / bt:affirmed link."""
    out: dict[str, list[tuple[str, str]]] = {}
    for row in rows(srv, "SELECT ?qid ?link ?f WHERE { GRAPH ?g { ?q a bt:Question ; bt:questionId ?qid . "
                         "OPTIONAL { ?q ?link ?f FILTER(?link IN (bt:produced, bt:affirmed)) } } }"):
        out.setdefault(str(row["qid"]), [])
        if "f" in row:
            out[str(row["qid"])].append((str(row["link"]).rsplit("#", 1)[-1], str(row["f"])))
    return out


def check_once(srv: OxigraphServer, expected: set[tuple[str, str, str]], answers: dict[str, tuple]) -> None:
    """Every expected fact is stored exactly once (one record, one value of each provenance
    property, one claim), nothing else is, and every answer links to its fact, one of them by
    bt:produced."""
    want = {str(fact_iri(h, r, t, "human-confirmed")): (h, r, t) for h, r, t in expected}
    counts = per_fact_counts(srv)
    assert set(counts) == set(want), (len(counts), len(want))
    bad = {f: c for f, c in counts.items() if set(c.values()) != {1}}
    assert not bad, f"facts stored more than once: {list(bad.items())[:3]}"
    got = links(srv)
    assert set(got) == set(answers), f"answers lost: {sorted(set(answers) - set(got))[:5]}"
    producers: Counter = Counter()
    for qid, fact in answers.items():
        f = str(fact_iri(*fact, "human-confirmed"))
        assert len(got[qid]) == 1 and got[qid][0][1] == f, (qid, got[qid])
        producers[f] += got[qid][0][0] == "produced"
    assert set(producers.values()) == {1}, [f for f, n in producers.items() if n != 1][:3]


def test_the_same_fact_twice_is_stored_once_and_the_second_answer_affirms_it(server):
    with KnowledgeBase(RemoteBackend(server.url, None), default_ontology(), server.url) as kb:
        kb.begin_session(1)
        assert kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna",
                                question_id="a1"))
        assert not kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Ben",
                                    question_id="b1"))
        for qid, person in (("a2", "Anna"), ("b2", "Ben")):
            kb.record_answer(QA(qid, "Is the apple in the kitchen?", "yes_no", T0, "yes", T0, person, "confirmed", 1,
                                "apple.o", "ObjInRoom", "kitchen.r"),
                             Fact("apple.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1, T0, person, qid))
        assert kb.count_facts() == 2
        assert [f.person for f in kb.facts_about("apple.o")] == ["Anna"]
    assert links(server)["b2"] == [("affirmed", str(fact_iri("apple.o", "ObjInRoom", "kitchen.r", "human-confirmed")))]


def test_a_fact_and_its_answer_are_one_update_whose_where_clause_guards_the_record():
    fact = fact_iri("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed")
    q = URIRef("https://w3id.org/bt-robot/instance/question/a1")
    g = URIRef("https://w3id.org/bt-robot/graph/session/1")
    bt = "https://w3id.org/bt-robot/ns#"
    quads = [(q, URIRef(bt + "produced"), fact, g), (fact, URIRef("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
                                                     URIRef(bt + "Fact"), g)]
    text, records = render_guarded([], quads)
    assert len(records) == 1 and len(records[0].quads) == 2
    assert "FILTER(!BOUND(?stored))" in text and "NOT EXISTS" not in text
    assert "INSERT DATA" not in text  # both quads belong to the guarded record


def test_two_racing_records_are_repaired_to_one(server):
    """Both writers' guards passed (as when Oxigraph commits two snapshot updates at once):
    the claims check keeps one record, the other answer affirms it."""
    kb_a = KnowledgeBase(RemoteBackend(server.url, None), default_ontology(), server.url)
    kb_a.begin_session(1)
    texts = []
    for qid, person in (("a1", "Anna"), ("b1", "Ben")):
        qa = QA(qid, "Is the mug in the kitchen?", "yes_no", T0, "yes", T0, person, "confirmed", 1,
                "mug.o", "ObjInRoom", "kitchen.r")
        q, g, quads = kb_a._qa_quads(qa)
        kb_a._produced(q, g, Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", 1, T0, person, qid), quads, [])
        text, records = render_guarded([], quads)
        # the guard stripped: what each writer's update does when both ran on the same snapshot
        texts.append(text.replace("FILTER(!BOUND(?stored))", ""))
    for text in texts:
        http(server).update(text)
    f = fact_iri("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed")
    assert per_fact_counts(server)[str(f)]["claims"] == 2  # the race happened
    backend = kb_a._backend
    assert isinstance(backend, RemoteBackend)
    backend.writer.check_claims([f])
    backend.writer.check_claims([f])  # a second repairer (the other robot) changes nothing
    assert backend.writer.stats.repairs == 1
    check_once(server, {("mug.o", "ObjInRoom", "kitchen.r")},
               {"a1": ("mug.o", "ObjInRoom", "kitchen.r"), "b1": ("mug.o", "ObjInRoom", "kitchen.r")})
    kb_a.close()


def run_writers(server: OxigraphServer, ranges: list[tuple[str, int, int]], journals: dict | None = None):
    start = time.time() + 3.0  # both import bt_robot first, then start together
    procs = [subprocess.Popen([sys.executable, str(WRITER), server.url, name, str(start), str(first), str(count)]
                              + ([str(journals[name])] if journals else []),
                              stdout=subprocess.PIPE, text=True) for name, first, count in ranges]
    return procs


def test_two_writer_processes_adding_overlapping_facts_store_each_once(server):
    from .fleet_writer import facts

    all_facts = facts()
    ranges = [("alpha", 200, 100), ("beta", 300, 100)]  # facts 0-99 both add, each at the same step
    outs = [p.communicate(timeout=600)[0] for p in run_writers(server, ranges)]
    answers, stats = {}, []
    for out in outs:
        for line in out.splitlines():
            rec = json.loads(line)
            if "qid" in rec:
                answers[rec["qid"]] = tuple(rec["fact"])
            else:
                stats.append(rec["stats"])
    assert len(answers) == 400 and len(stats) == 2
    expected = {tuple(f) for f in all_facts[0:100] + all_facts[200:400]}
    check_once(server, expected, answers)
    print("writer stats:", stats)


def count_questions(server: OxigraphServer) -> int:
    try:
        return int(rows(server, "SELECT (COUNT(?q) AS ?n) WHERE { GRAPH ?g { ?q a bt:Question } }")[0]["n"])
    except OSError:
        return 0


def test_a_server_killed_mid_writes_loses_nothing_acknowledged_and_stores_nothing_twice(server, tmp_path):
    """kill -9 of the real server while two robots write, restarted on the same directory: the
    robots journal meanwhile and replay after; every acknowledged answer is stored, each fact once."""
    from .fleet_writer import facts

    all_facts = facts()
    journals = {"alpha": tmp_path / "alpha.journal", "beta": tmp_path / "beta.journal"}
    start = time.time() + 3.0
    procs = [subprocess.Popen([sys.executable, str(WRITER), server.url, name, str(start), str(first), "100",
                               str(journals[name]), "0.02"], stdout=subprocess.PIPE, text=True)
             for name, first in (("alpha", 200), ("beta", 300))]
    deadline = time.monotonic() + 120
    while count_questions(server) < 60:
        assert time.monotonic() < deadline, "the writers did not get going"
        time.sleep(0.02)
    server.kill()  # kill -9, mid-writes
    deadline = time.monotonic() + 120
    while not any(j.exists() and j.stat().st_size for j in journals.values()):  # a write found it down
        assert all(p.poll() is None for p in procs), "a writer stopped while the server was down"
        assert time.monotonic() < deadline, "no writer journalled an answer while the server was down"
        time.sleep(0.02)
    assert all(p.poll() is None for p in procs), "a writer stopped while the server was down"
    server.start()
    outs = [p.communicate(timeout=600)[0] for p in procs]
    assert all(p.returncode == 0 for p in procs)
    answers, stats = {}, []
    for out in outs:
        for line in out.splitlines():
            rec = json.loads(line)
            if "qid" in rec:
                answers[rec["qid"]] = tuple(rec["fact"])
            else:
                stats.append(rec["stats"])
    assert len(answers) == 400  # every answer was acknowledged, server or not
    assert sum(s["journalled"] for s in stats) > 0 and sum(s["replayed"] for s in stats) > 0  # the outage was lived
    assert all(j.read_text() == "" for j in journals.values())
    check_once(server, {tuple(f) for f in all_facts[0:100] + all_facts[200:400]}, answers)
    print("writer stats:", stats)


def test_replaying_a_journal_twice_stores_nothing_twice(server, tmp_path):
    """The robot journals while the server is down; the journal is replayed, then replayed again
    as after a crash before it was cleared."""
    from bt_robot.kb.remote import Journal

    journal = tmp_path / "robot.journal"
    backend = RemoteBackend(server.url, None, journal)
    kb = KnowledgeBase(backend, default_ontology(), server.url)
    kb.begin_session(1)
    server.kill()
    answers = {}
    for i, (h, r, t) in enumerate([("mug.o", "ObjInRoom", "kitchen.r"), ("apple.o", "ObjInRoom", "kitchen.r"),
                                   ("mug.o", "ObjInRoom", "kitchen.r")]):
        qid = f"q{i}"
        kb.record_answer(QA(qid, "?", "yes_no", T0, "yes", T0, "Anna", "confirmed", 1, h, r, t),
                         Fact(h, r, t, "human-confirmed", 1, T0, "Anna", qid))
        answers[qid] = (h, r, t)
    assert len(Journal(journal)) == 3 and backend.writer.stats.journalled == 3
    entries = Journal(journal).entries()
    server.start()
    backend.flush(timeout=30)
    assert len(Journal(journal)) == 0
    for entry in entries:  # a second replay of the same journal
        http(server).update(entry["update"])
    backend.writer.check_claims([URIRef(f) for e in entries for f in e["facts"]])
    check_once(server, {("mug.o", "ObjInRoom", "kitchen.r"), ("apple.o", "ObjInRoom", "kitchen.r")}, answers)
    assert [a.question_id for a in kb.answers()] == ["q0", "q1", "q2"]
    kb.close()


def test_a_journal_line_torn_by_a_crash_is_skipped_and_a_damaged_one_is_named(tmp_path):
    from bt_robot.errors import UserError
    from bt_robot.kb.remote import Journal

    path = tmp_path / "j"
    j = Journal(path)
    j.append("INSERT DATA { <urn:a> <urn:b> <urn:c> }", [])
    with open(path, "a") as fh:
        fh.write('{"id": "x", "upd')  # the write that was cut short: never acknowledged
    assert [e["update"] for e in Journal(path).entries()] == ["INSERT DATA { <urn:a> <urn:b> <urn:c> }"]
    with open(path, "a") as fh:
        fh.write("\n" + json.dumps({"id": "y", "update": "INSERT DATA {}", "facts": []}) + "\n")
    with pytest.raises(UserError, match=r"j:2: damaged journal line"):
        Journal(path).entries()


def test_without_a_journal_a_down_server_is_an_error_naming_it_and_nothing_is_acknowledged(tmp_path):
    from bt_robot.errors import UserError
    from bt_robot.kb.remote import RemoteWriter

    srv = OxigraphServer(tmp_path / "oxigraph")  # never started
    writer = RemoteWriter(http(srv))
    with pytest.raises(UserError, match=rf"127.0.0.1:{srv.port}/update.*nothing was written"):
        writer.send("INSERT DATA { <urn:a> <urn:b> <urn:c> }")
