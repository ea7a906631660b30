"""bt-robot fleet end to end: 2 generated homes, 1 session, a real `oxigraph serve` (--serve),
killed once (kill -9) while the homes run and restarted by the fleet on the same directory."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pyoxigraph as ox
import pytest

from bt_robot.exam import Exam
from bt_robot.fleet.audit import audit
from bt_robot.fleet.server import oxigraph_cli
from bt_robot.fleet.shared import is_general
from bt_robot.kb import KnowledgeBase
from bt_robot.kb.terms import fact_iri

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(oxigraph_cli() is None, reason="the oxigraph CLI (pip install oxigraph) is missing")]

BT = "https://w3id.org/bt-robot/ns#"
SHARED = "https://w3id.org/bt-robot/graph/shared"
PLACE_RELATIONS = ("ObjInRoom", "ObjInLoc", "ObjOnLoc", "LocInRoom")


def select(store: ox.Store, text: str) -> list:
    return list(store.query("PREFIX bt: <" + BT + "> " + text))


@pytest.fixture(scope="module")
def killed_fleet(tmp_path_factory) -> tuple[Path, str]:
    """One fleet read by the tests below: 2 founding homes and 1 that joins (--join 1), 1 session, its
    server killed (kill -9) once while the founders run. (The server kill and the home that joins
    were two fleets; one run now carries both, and every assertion of each is made on it.)"""
    d = tmp_path_factory.mktemp("fleet") / "fleet"
    proc = subprocess.Popen([sys.executable, "-m", "bt_robot.cli", "fleet", "--homes", "2", "--join", "1", "--serve",
                             "--sessions", "1", "--no-render", "--seed", "900", "--run-dir", str(d)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 600
    # mid-run: once both founding homes' robots have started (their KBs exist), kill -9 the server
    while not all((d / f"home_{i}" / "kb" / "FORMAT").exists() for i in range(2)):
        assert proc.poll() is None, proc.stdout.read() if proc.stdout else ""
        assert time.monotonic() < deadline
        time.sleep(0.2)
    pid = json.loads((d / "server.json").read_text())["pid"]
    os.kill(pid, signal.SIGKILL)
    out, _ = proc.communicate(timeout=1800)
    assert proc.returncode == 0, out[-3000:]
    return d, out


def test_fleet_of_homes_shares_confirmed_facts_once_through_a_server_killed_mid_run(killed_fleet):
    d, out = killed_fleet
    assert "done: 2 homes (+1 joined) x 1 sessions" in out
    check_fleet(d)
    print(out[-1500:])


HOMES = ("home_0", "home_1", "home_2")  # two founders, one that joined


def check_fleet(d: Path) -> None:
    """What a finished 1-session fleet of HOMES whose server was killed once must hold."""
    summary = json.loads((d / "summary.json").read_text())
    assert summary["server_restarts"] == 1 and summary["server_errors"] == []
    assert all(w["down_since"] is None for w in summary["writers"].values())
    journals = [d / h / "shared.journal" for h in HOMES]  # made by the first journalled update
    assert all(not j.exists() or j.read_text() == "" for j in journals)

    # what each home's people confirmed, from the homes' own KBs
    confirmed: dict[str, list] = {}
    for h in HOMES:
        with KnowledgeBase.open(d / h / "kb", read_only=True) as kb:
            confirmed[h] = kb.confirmed_in_session(1)
    assert all(confirmed.values()), "a home confirmed nothing: nothing to share was tested"
    places = [f for facts in confirmed.values() for f in facts if not is_general(f.relation)]
    assert places, "no home confirmed where it keeps something: that it stays home was not tested"
    confirmed = {h: [f for f in facts if is_general(f.relation)] for h, facts in confirmed.items()}
    want = {str(fact_iri(f.head, f.relation, f.tail, f.source)) for facts in confirmed.values() for f in facts}

    store = ox.Store.read_only(str(d / "server" / "oxigraph"))  # the server is stopped: its directory
    g = f"<{SHARED}>"
    records = Counter(r["f"].value for r in select(store, f"SELECT ?f ?p ?o WHERE {{ GRAPH {g} {{ ?f a bt:Fact ; "
                                                          "bt:head ?o } }"))
    assert set(records) == want  # nothing lost, nothing that was not confirmed
    assert set(records.values()) == {1}  # each record once
    graphs = select(store, "SELECT ?f (COUNT(DISTINCT ?gr) AS ?n) WHERE { GRAPH ?gr { ?f a bt:Fact } } GROUP BY ?f")
    assert {int(r["n"].value) for r in graphs} == {1}
    contributions = Counter(r["home"].value for r in select(
        store, f"SELECT ?c ?home WHERE {{ GRAPH {g} {{ ?c a bt:Contribution ; bt:home ?home ; bt:contributes ?f }} }}"))
    assert contributions == Counter({h: len({(f.head, f.relation, f.tail, f.source, f.question_id) for f in facts})
                                     for h, facts in confirmed.items()})
    homes = {r["n"].value for r in select(store, f"SELECT ?n WHERE {{ GRAPH {g} {{ ?h a bt:Home ; "
                                                 "<http://www.w3.org/2000/01/rdf-schema#label> ?n } }")}
    assert homes == set(HOMES)  # the founders' written before the kill: kept by the server
    # no home's experience left it: no observation, no instance, no current state on the server
    assert not bool(store.query("ASK { GRAPH ?g { ?o a <http://www.w3.org/ns/sosa/Observation> } }"))
    assert not bool(store.query("ASK { GRAPH ?g { ?i <" + BT + "objectClass> ?c } }"))
    assert {str(q.graph_name.value) for q in store.quads_for_pattern(None, None, None)} <= {
        SHARED, "https://w3id.org/bt-robot/graph/claims"}
    # nor where its people keep things: no fact of a relation into a room or a location
    assert not [q for q in store.quads_for_pattern(None, None, None)
                if q.predicate.value.startswith(BT) and q.predicate.value[len(BT):] in PLACE_RELATIONS]
    del store  # the audit opens the directory itself
    a = audit(d)  # the same, as bench/bench_fleet_kill.py counts it
    assert (a["lost"], a["doubled"], a["extra"], a["observations_on_server"]) == ([], [], [], 0)
    assert a["contributions"] == a["contributions_expected"] == sum(contributions.values())


def test_fleet_refuses_what_it_cannot_do_with_a_message_naming_it(tmp_path):
    run = [sys.executable, "-m", "bt_robot.cli", "fleet", "--run-dir", str(tmp_path / "f")]
    p = subprocess.run(run + ["--homes", "0", "--serve"], capture_output=True, text=True)
    assert p.returncode == 2 and "--homes 0: give at least 1 home" in p.stderr
    p = subprocess.run(run + ["--homes", "1", "--server", "localhost:7878"], capture_output=True, text=True)
    assert p.returncode == 2 and "'localhost:7878': give an http(s):// URL with a host" in p.stderr
    p = subprocess.run(run + ["--homes", "1"], capture_output=True, text=True)
    assert p.returncode == 2 and "one of the arguments --serve --server is required" in p.stderr


def test_a_home_that_joins_trains_its_first_model_on_the_other_homes_general_facts_but_never_on_its_exam(killed_fleet):
    d, out = killed_fleet
    assert "done: 2 homes (+1 joined) x 1 sessions" in out
    summary = json.loads((d / "summary.json").read_text())
    assert summary["pooled_in"]["home_0"] == {"1": 0} and summary["pooled_in"]["home_2"]["1"] > 0
    pooled = [json.loads(line) for line in (d / "home_2" / "pooled.jsonl").read_text().splitlines()]
    assert {tuple(c.split("/")[0] for c in f["contributors"]) for f in pooled} <= {("home_0",), ("home_1",),
                                                                                   ("home_0", "home_1")}
    exam = {t for name in ("home", "general", "valid") for t in Exam.read_split(d / "home_2" / "exam", name)}
    with KnowledgeBase.open(d / "home_2" / "kb", read_only=True) as kb:
        held = kb.fact_rows(sources=["fleet"])
    assert held and all(s == 0 for *_, s in held)  # taken in before its first question, with its prior
    assert {(h, r, t) for h, r, t, _, _ in held} <= {(f["head"], f["relation"], f["tail"]) for f in pooled}
    assert not {(h, r, t) for h, r, t, _, _ in held} & exam  # the pool never brings in an exam triple
    assert all(is_general(r) for _, r, _, _, _ in held)
    first = json.loads((d / "home_2" / "sessions.jsonl").read_text().splitlines()[0])
    assert first["session"] == 0 and first["fleet_facts"] == len(held) and first["exam_taught"] == 0
    assert first["train_facts"] == 786 + len(held)
