"""SPARQL from people (``bt-robot sparql``, the page's box): argument order, limits checked before
the engine sees the text, SERVICE / LOAD refused, a time limit, a row cap, read-only opens."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from bt_robot import cli
from bt_robot.errors import UserError
from bt_robot.kb import Fact, KnowledgeBase
from bt_robot.kb.safety import MAX_NESTING, PageQueries, check_query_text

from .conftest import obs

COUNT = "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }"
# about 2.5 s on the fixture's 1,100 quads (an idle machine): past a 1 s limit, yet it ends soon after
# 60 x 800^2 rows to count: about 38 million, some 6 s of work on an idle machine of this kind
PAGE_JOIN = ("SELECT (COUNT(*) AS ?n) WHERE { VALUES ?k { " + " ".join(str(k) for k in range(60))
             + " } GRAPH ?g { ?a ?p ?b . ?c ?q ?d } }")
BIG_JOIN = "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?a ?p ?b . ?c ?q ?d . ?e ?r ?f . ?h ?i ?j } }"


def nested(depth: int) -> str:
    return "SELECT * WHERE { " + "{ " * depth + "?s ?p ?o " + "} " * depth + "}"


@pytest.fixture
def run_dir(tmp_path):
    with KnowledgeBase.open(tmp_path / "run" / "kb") as kb:
        kb.begin_session(1)
        for i in range(30):
            kb.record_observation(obs(f"mug_{i}", "mug.o", "countertop_1", "countertop.l", i))
        kb.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed"))
    return tmp_path / "run"


def triples(run_dir) -> int:
    with KnowledgeBase.open(run_dir / "kb", create=False, read_only=True) as kb:
        return int(kb.query(COUNT).rows[0][0])


def test_options_after_the_run_directory(run_dir, capsys):
    assert cli.main(["sparql", str(run_dir), "--format", "csv", "ASK { GRAPH ?g { ?s ?p ?o } }"]) == 0
    assert capsys.readouterr().out.splitlines() == ["boolean", "true"]
    assert cli.main(["sparql", "--format", "csv", str(run_dir), "ASK { }"]) == 0
    with pytest.raises(SystemExit) as exc:  # an unknown option is still refused, by argparse
        cli.main(["sparql", str(run_dir), "ASK { }", "--bogus"])
    assert exc.value.code == 2


def test_a_deeply_nested_query_is_refused_before_oxigraph_sees_it(run_dir):
    # 3000 levels made pyoxigraph's parser end the process with a segfault (exit 139)
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "sparql", str(run_dir), nested(3000)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    assert f"deeper than {MAX_NESTING} levels at line 1, column" in out.stderr
    assert "Traceback" not in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_limits_of_the_text():
    check_query_text(nested(MAX_NESTING - 1))
    with pytest.raises(UserError, match="deeper than"):
        check_query_text(nested(MAX_NESTING))
    with pytest.raises(UserError, match="characters; at most"):
        check_query_text("SELECT * WHERE { ?s ?p ?o } #" + "x" * 70_000)
    # braces in strings, IRIs and comments, and a variable named ?service, are not counted
    check_query_text('SELECT ?service WHERE { BIND("' + "{" * 500 + '" AS ?service) } # ' + "{" * 500 + " LOAD")
    check_query_text("SELECT * WHERE { ?s <http://x/load> ?o . ?s ex:service ?o }")
    for text in ("SELECT * WHERE { SERVICE <http://127.0.0.1:9/sparql> { ?s ?p ?o } }",
                 "select * where { service silent <http://x/> { ?s ?p ?o } }", "LOAD <file:///etc/passwd>"):
        with pytest.raises(UserError, match="refused unless allowed"):
            check_query_text(text)
        check_query_text(text, allow_remote=True)


def test_service_and_load_are_refused_without_the_flag(run_dir, capsys):
    before = triples(run_dir)
    assert cli.main(["sparql", str(run_dir), "--write", "LOAD <file:///etc/hostname> INTO GRAPH <urn:x>"]) == 2
    assert "--allow-remote" in capsys.readouterr().err
    assert cli.main(["sparql", str(run_dir), "SELECT * WHERE { SERVICE <http://127.0.0.1:9/q> { ?s ?p ?o } }"]) == 2
    assert triples(run_dir) == before


def test_text_that_starts_with_no_keyword_is_named_not_called_empty():
    from bt_robot.errors import UserError
    from bt_robot.kb.sparql import sparql_form

    with pytest.raises(UserError, match=r"starts with '<script>alert\(1\)</script>', not a query form"):
        sparql_form("<script>alert(1)</script>")
    with pytest.raises(UserError, match="empty SPARQL text"):
        sparql_form("  # only a comment\n")


def test_a_typo_is_not_called_an_update(run_dir, capsys):
    assert cli.main(["sparql", str(run_dir), "SELEC ?s WHERE { ?s ?p ?o }"]) == 2
    err = capsys.readouterr().err
    assert "not a SPARQL query form (did you mean SELECT?)" in err and "Update" not in err


def test_rows_are_capped_with_a_message(run_dir, capsys):
    assert cli.main(["sparql", str(run_dir), "--max-rows", "5", "SELECT ?s WHERE { GRAPH ?g { ?s ?p ?o } }"]) == 0
    out = capsys.readouterr().out
    assert "(5 rows)" in out and "more than 5 rows; the first 5 are shown" in out
    assert cli.main(["sparql", str(run_dir), "--max-rows", "5", "--format", "csv",
                     "SELECT ?s WHERE { GRAPH ?g { ?s ?p ?o } }"]) == 0
    captured = capsys.readouterr()
    assert len(captured.out.splitlines()) == 6 and "stopped: more than 5 rows" in captured.err


def test_a_query_past_its_time_limit_ends_the_command(run_dir):
    t0 = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "sparql", str(run_dir), "--timeout", "1", BIG_JOIN],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "did not finish within 1 s" in out.stderr, out.stderr
    assert time.monotonic() - t0 < 60  # it did not run the join to its end
    assert "Traceback" not in out.stderr
    with KnowledgeBase.open(run_dir / "kb", create=False, read_only=True):  # its lock was released
        pass


def test_read_only_commands_leave_the_store_as_it_was(run_dir):
    store = run_dir / "kb" / "oxigraph"
    before = sorted(p.name for p in store.iterdir())
    assert cli.main(["sparql", str(run_dir), "ASK { }"]) == 0
    assert cli.main(["check", str(run_dir)]) in (0, 1, 2)
    after = sorted(p.name for p in store.iterdir())
    assert after == before and not any(n.startswith("LOG.old") for n in after if n not in before)


def test_a_missing_store_is_not_created(run_dir, capsys):
    import shutil

    shutil.rmtree(run_dir / "kb" / "oxigraph")
    assert cli.main(["sparql", str(run_dir), "ASK { }"]) == 2
    assert "missing or incomplete" in capsys.readouterr().err
    assert not (run_dir / "kb" / "oxigraph").exists()
    with pytest.raises(UserError, match="missing or incomplete"):
        KnowledgeBase.open(run_dir / "kb", create=False)
    assert not (run_dir / "kb" / "oxigraph").exists()


def test_sparql_file_that_is_binary_or_a_directory(run_dir, tmp_path, capsys):
    binary = tmp_path / "q.rq"
    binary.write_bytes(b"\xff\xfe\x00SELECT")
    assert cli.main(["sparql", str(run_dir), "-f", str(binary)]) == 2
    assert "not UTF-8 text" in capsys.readouterr().err
    assert cli.main(["sparql", str(run_dir), "-f", str(tmp_path)]) == 2
    assert "not a file" in capsys.readouterr().err


class _Silent(BaseHTTPRequestHandler):
    release = threading.Event()

    def do_GET(self):  # noqa: N802 - does not answer until the test ends
        self.release.wait(60)

    do_POST = do_GET

    def log_message(self, *a):
        pass


def test_an_endpoint_that_never_answers_or_refuses(capsys):
    server = ThreadingHTTPServer(("127.0.0.1", 0), _Silent)
    _Silent.release.clear()
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        url = f"http://127.0.0.1:{server.server_port}/sparql"
        t0 = time.monotonic()
        assert cli.main(["sparql", url, "--timeout", "1", "ASK { ?s ?p ?o }"]) == 2
        assert "did not answer within 1 s" in capsys.readouterr().err
        assert time.monotonic() - t0 < 10  # --timeout is honoured from the first request (it was 30 s)
        # an update without --write is refused before the endpoint is even asked
        assert cli.main(["sparql", url, "DROP ALL"]) == 2
        assert "this is a SPARQL Update (DROP)" in capsys.readouterr().err
    finally:
        _Silent.release.set()
        server.shutdown()
        server.server_close()
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert cli.main(["sparql", f"http://127.0.0.1:{port}/sparql", "ASK {}"]) == 2
    assert "refused the connection" in capsys.readouterr().err


def test_page_queries_are_limited_and_do_not_hold_the_kb(tmp_path):
    with KnowledgeBase.open(tmp_path / "kb") as kb:
        kb.begin_session(1)
        for i in range(30):
            kb.record_observation(obs(f"mug_{i}", "mug.o", "countertop_1", "countertop.l", i))
        page = PageQueries(kb, seconds=1.0, max_rows=3)
        assert page(nested(3000)).startswith("error: the SPARQL text nests")
        assert "refused unless allowed" in page("SELECT * WHERE { SERVICE <http://127.0.0.1:9/> { ?s ?p ?o } }")
        assert "more than 3 rows" in page("SELECT ?s WHERE { GRAPH ?g { ?s ?p ?o } }")
        assert "not a SPARQL query form" in page("SELEC ?x {}") and "Update" in page("DROP ALL")
        slow = PageQueries(kb, seconds=0.2, max_rows=3)(PAGE_JOIN)  # a short limit: the join outlasts it anywhere
        assert "did not finish within 0.2 s" in slow or "time limit ran out" in slow
        # meanwhile (the join may still run) the robot's writes go on: the page holds no KB lock
        kb.record_observation(obs("mug_99", "mug.o", "countertop_1", "countertop.l", 99))
        assert kb.last_seen("mug_99")


def test_the_robot_page_handler_uses_the_limits(tmp_path):
    from bt_robot.robot import PageHandlers

    with KnowledgeBase.open(tmp_path / "kb") as kb:
        page = PageHandlers(kb)
        assert page.sparql(nested(3000)).startswith("error: the SPARQL text nests")
        assert page.sparql("ASK { ?s ?p ?o }") == "no"
