"""The SPARQL guard decides from a real parse and a scan that follows every reading of the text:
SERVICE, LOAD and deep nesting are refused however they are spelled (fuzzed with hypothesis over
SPARQL's escapes, IRIs, strings and comments), and what only looks like them is not. The page's
queries run behind a process wall: a worker that dies or overruns leaves the robot running."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_robot.errors import UserError
from bt_robot.kb import KnowledgeBase
from bt_robot.kb.guard import nesting_depth
from bt_robot.kb.safety import MAX_NESTING, PageQueries, check_query_text

from .conftest import obs

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# decoys: text that may sit before the real pattern, each legal SPARQL in a group, each holding a
# character a hand-written scan misreads (an escaped quote in a local name, a '<' that is "less
# than", an IRI holding # ' ( ), strings of each form with escapes, comments, variables named so)
DECOYS = st.sampled_from([
    "?s bt:a\\' ?o .", "?s bt:a\\( ?o .", "?s bt:a\\) ?o .", "?s bt:a\\# ?o .", "?s bt:x\\'\\' ?o .",
    "FILTER(?a<?b)", "FILTER(?a < ?b && ?c > ?d)", "FILTER(?a<1||?b>2)",
    "?s <http://x/#service> ?o .", "?s <http://x/it's(> ?o .", "?s <http://x/a)]> ?o .",
    "BIND('}' AS ?v1)", 'BIND("\\"}}" AS ?v2)', "BIND('''}'' }''' AS ?v3)", 'BIND("""}\n}""" AS ?v4)',
    "BIND('\\'' AS ?v5)", "# } ) ] SERVICE LOAD\n", "?service ?load ?x .", "?s bt:service bt:LOAD .",
    "BIND(\"\\u00e9\" AS ?v6)", "",
])
SPACE = st.sampled_from([" ", "\n", "\t", "  ", " #c\n", "\r\n"])


def _case(word: str, flips: list[bool]) -> str:
    return "".join(c.upper() if f else c.lower() for c, f in zip(word, flips + [False] * len(word)))


@st.composite
def with_service(draw) -> str:
    """A query whose parse holds a SERVICE, behind decoys and odd spelling."""
    before = " ".join(draw(st.lists(DECOYS, max_size=4)))
    service = _case("SERVICE", draw(st.lists(st.booleans(), min_size=7, max_size=7)))
    silent = draw(st.sampled_from(["", " SILENT", " silent"]))
    iri = draw(st.sampled_from(["<http://127.0.0.1:8/sparql>", "<http://x/a#b>", "?endpoint", "bt:there",
                                "<file:///etc/passwd>"]))
    sp = draw(SPACE)
    return f"SELECT * WHERE {{ {before}{sp}{service}{silent}{sp}{iri}{sp}{{ ?s ?p ?o }} }}"


@st.composite
def with_load(draw) -> str:
    """An update holding a LOAD (maybe after other operations), oddly spelt."""
    load = _case("LOAD", draw(st.lists(st.booleans(), min_size=4, max_size=4)))
    first = draw(st.sampled_from(["", "INSERT DATA { GRAPH <urn:g> { <urn:a> <urn:p> 'x;LOAD' } } ;",
                                  "CLEAR SILENT GRAPH <urn:g> ;", "# LOAD\n"]))
    target = draw(st.sampled_from(["<file:///etc/hostname>", "<http://127.0.0.1:8/x.ttl>", "<http://x/#'>"]))
    into = draw(st.sampled_from(["", " INTO GRAPH <urn:x>"]))
    return f"{first}{draw(SPACE)}{load}{draw(st.sampled_from(['', ' SILENT']))} {target}{into}"


@st.composite
def deep(draw) -> tuple[str, int]:
    """A query nested deeper than the limit (groups, FILTER brackets, blank-node lists, OPTIONAL,
    EXISTS), with decoys between the levels; and its depth by construction."""
    depth = draw(st.integers(MAX_NESTING + 1, 400))
    kind = draw(st.sampled_from(["group", "filter", "blank", "mixed"]))
    decoy = draw(DECOYS)
    if kind == "group":
        body = ("{ " + decoy + " ") * depth + "?s ?p ?o" + " }" * depth
    elif kind == "filter":
        body = f"{decoy} FILTER(" + "(" * depth + "1" + ")" * depth + ")"
    elif kind == "blank":
        body = f"{decoy} ?s ?p " + "[ ?p " * depth + "1" + " ]" * depth
    else:
        body = f"{decoy} " + "OPTIONAL { FILTER EXISTS { " * (depth // 2) + "?s ?p ?o" + " } }" * (depth // 2)
    return "SELECT * WHERE { " + body + " }", depth


@SETTINGS
@given(text=with_service())
def test_service_is_refused_however_spelt(text):
    with pytest.raises(UserError, match="SERVICE reaches outside|malformed SPARQL"):
        check_query_text(text)


@SETTINGS
@given(text=with_load())
def test_load_is_refused_however_spelt(text):
    with pytest.raises(UserError, match="LOAD reaches outside|malformed SPARQL"):
        check_query_text(text)


@SETTINGS
@given(case=deep())
def test_deep_nesting_is_refused_however_spelt(case):
    text, depth = case
    assert nesting_depth(text)[0] >= depth
    with pytest.raises(UserError, match=f"deeper than {MAX_NESTING} levels"):
        check_query_text(text)


@SETTINGS
@given(decoys=st.lists(DECOYS, max_size=6), sp=SPACE)
def test_what_only_looks_like_service_or_load_is_accepted(decoys, sp):
    # the decoys spell SERVICE and LOAD in IRIs, strings, comments and names, and hold brackets
    # in strings, IRIs and comments: none of it is an operation or a level of nesting
    text = "SELECT * WHERE {" + sp + sp.join(decoys) + sp + "?s ?p ?o }"
    check_query_text(text)


def test_the_tricks_that_fooled_the_hand_scan():
    hidden = "SELECT * WHERE { ?s bt:a\\' ?o . " + "{ " * 3000 + "?s ?p ?o" + " }" * 3000 + " }"
    with pytest.raises(UserError, match="deeper than"):
        check_query_text(hidden)
    less_than = "SELECT * WHERE { FILTER((?x<" + "(" * 500 + "1" + ")" * 500 + ">0)) }"
    with pytest.raises(UserError, match="deeper than"):
        check_query_text(less_than)
    with pytest.raises(UserError, match="SERVICE"):
        check_query_text("SELECT * WHERE { ?s bt:a\\' ?o . SERVICE <http://127.0.0.1:8/q> { ?s ?p ?o } }")
    with pytest.raises(UserError, match="SERVICE"):
        check_query_text("SELECT * WHERE { FILTER(?a<?b) SERVICE <http://127.0.0.1:8/q> { ?s ?p ?o } }")
    check_query_text("SELECT * WHERE { SERVICE <http://x/> { ?s ?p ?o } }", allow_remote=True)


@pytest.fixture
def kb(tmp_path):
    with KnowledgeBase.open(tmp_path / "kb") as kb:
        kb.begin_session(1)
        for i in range(5):
            kb.record_observation(obs(f"mug_{i}", "mug.o", "countertop_1", "countertop.l", i))
        yield kb


SLOW = ("SELECT (COUNT(*) AS ?n) WHERE { VALUES ?k { " + " ".join(map(str, range(10000))) + " } VALUES ?j { "
        + " ".join(map(str, range(3000))) + " } }")


def _cpu_ticks(pid: int) -> int:
    """The user and system CPU time ``pid`` has used so far, in clock ticks (/proc/PID/stat)."""
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])


class _Sent:
    """A worker's stdin that tells when a request has been flushed to it (the query handed over)."""

    def __init__(self, f) -> None:
        self.f, self.event = f, threading.Event()

    def write(self, data: bytes) -> int:
        return self.f.write(data)

    def flush(self) -> None:
        self.f.flush()
        self.event.set()

    def close(self) -> None:
        self.f.close()


def test_a_crash_of_the_page_query_ends_only_its_worker(kb):
    page = PageQueries(kb, seconds=30)
    try:
        assert page("ASK { GRAPH ?g { ?s ?p ?o } }") == "yes"
        proc = page.worker._proc
        first = proc.pid
        proc.stdin = sent = _Sent(proc.stdin)

        def crash() -> None:  # the process running the query dies (as by a crash of the parser or engine, or
            # the kernel's OOM killer); an outside SIGSEGV may be caught by the engine's threads' handler
            sent.event.wait(120)  # the query handed to this worker (after the snapshot, however long it took)
            idle = _cpu_ticks(first)
            deadline = time.monotonic() + 60
            while _cpu_ticks(first) <= idle and time.monotonic() < deadline:
                time.sleep(0.01)  # until the worker has read the query and works on it
            os.kill(first, signal.SIGKILL)

        threading.Thread(target=crash, daemon=True).start()
        assert "ended the process that ran it (signal SIGKILL)" in page(SLOW)
        kb.record_observation(obs("mug_9", "mug.o", "countertop_1", "countertop.l", 9))  # the robot goes on
        assert page("ASK { GRAPH ?g { ?s ?p ?o } }") == "yes"  # a new worker answers
        assert page.worker._proc.pid != first
        # past its limit the worker is killed (the query is stopped, not left running)
        short = PageQueries(kb, seconds=0.5)
        try:
            assert "did not finish within 0.5 s" in short(SLOW)
            assert short.worker._proc is None
        finally:
            short.close()
        # the page sees what the robot wrote up to its query: each query reads a fresh snapshot
        rows = page("SELECT ?i WHERE { GRAPH ?g { ?o sosa:hasFeatureOfInterest ?i } }")
        assert "mug_9" in rows
        assert not [p for p in os.listdir(kb.location) if p.startswith(".page-query")]  # snapshots removed
    finally:
        page.close()


def test_a_worker_whose_output_ends_before_it_exits_is_reported_dead_not_overrun(tmp_path):
    """A killed process's pipes close before it can be waited for; on a loaded machine that window
    is long. A worker that closes its output, then dies a moment later, died: it did not overrun."""
    import subprocess
    import sys

    from bt_robot.kb.sandbox import QueryWorker, WorkerDied

    dying = ("import os, signal, sys, time; print('ready', flush=True); sys.stdin.readline(); "
             "os.close(1); time.sleep(1.0); os.kill(os.getpid(), signal.SIGKILL)")
    worker = QueryWorker()
    worker._proc = subprocess.Popen([sys.executable, "-c", dying], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    try:
        assert worker._read_line(time.monotonic() + 60) == b"ready"
        with pytest.raises(WorkerDied, match=r"ended the process that ran it \(signal SIGKILL\)"):
            worker.run(tmp_path, "ASK { ?s ?p ?o }", seconds=30, max_rows=None)
    finally:
        worker.stop()
