"""The KB from two threads at once, and over a SPARQL 1.1 endpoint (a fleet sharing one KB)."""

from __future__ import annotations

import threading
import urllib.parse
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pyoxigraph as ox
import pytest

from bt_robot.kb import Fact, KnowledgeBase

from .conftest import T0, obs


def test_writer_thread_and_reader_thread(tmp_path):
    errors: list[BaseException] = []
    with KnowledgeBase.open(tmp_path / "kb") as kb:
        kb.begin_session(1)
        done = threading.Event()

        def write():
            try:
                for i in range(120):
                    kb.record_observation(obs(f"mug_{i % 7}", "mug.o", f"countertop_{i % 3}", "countertop.l", i))
            except BaseException as exc:  # pragma: no cover - reported below
                errors.append(exc)
            finally:
                done.set()

        def read():
            try:
                while not done.is_set():
                    kb.query("SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?s ?p ?o } }")
                    for s in kb.instances():
                        assert s.cls == "mug.o"
            except BaseException as exc:  # pragma: no cover
                errors.append(exc)

        threads = [threading.Thread(target=write), threading.Thread(target=read)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        assert not errors, errors
        assert len(kb.instances()) == 7
        assert len(kb.history("mug_0")) == 18


class _Endpoint(BaseHTTPRequestHandler):
    """A minimal SPARQL 1.1 protocol server over a pyoxigraph Store (query + update)."""

    store: ox.Store

    def log_message(self, *args):  # quiet
        pass

    def _params(self) -> dict:
        url = urllib.parse.urlparse(self.path)
        params = dict(urllib.parse.parse_qsl(url.query))
        if self.command == "POST":
            body = self.rfile.read(int(self.headers.get("Content-Length", 0))).decode()
            ctype = self.headers.get("Content-Type", "")
            if "application/x-www-form-urlencoded" in ctype:
                params.update(urllib.parse.parse_qsl(body))
            elif "sparql-update" in ctype:
                params["update"] = body
            elif "sparql-query" in ctype:
                params["query"] = body
        return params

    def _handle(self):
        params = self._params()
        try:
            if "update" in params:
                self.store.update(params["update"])
                self.send_response(204)
                self.end_headers()
                return
            result = self.store.query(params["query"])
            if isinstance(result, ox.QueryTriples):
                data, ctype = result.serialize(format=ox.RdfFormat.N_TRIPLES), "application/n-triples"
            else:
                data, ctype = result.serialize(format=ox.QueryResultsFormat.XML), "application/sparql-results+xml"
        except SyntaxError as exc:
            self.send_response(400)
            self.end_headers()
            self.wfile.write(str(exc).encode())
            return
        self.send_response(200)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    do_GET = _handle
    do_POST = _handle


@pytest.fixture
def endpoint():
    handler = type("Handler", (_Endpoint,), {"store": ox.Store()})
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/query"
    server.shutdown()


def test_remote_endpoint_shared_by_two_robots(endpoint):
    with KnowledgeBase.open(endpoint) as robot_a, KnowledgeBase.open(endpoint) as robot_b:
        assert robot_a.kind == "remote"
        robot_a.begin_session(1)
        robot_a.record_observation(obs("mug_2", "mug.o", "countertop_1", "countertop.l", 0))
        assert robot_a.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed", time=T0, person="Anna"))
        # the other robot sees it, and does not store it twice
        assert robot_b.last_seen("mug_2")[0].location == "countertop_1"
        assert robot_b.add_fact(Fact("mug.o", "ObjInRoom", "kitchen.r", "human-confirmed")) is False
        assert robot_b.general_facts() == [("mug.o", "ObjInRoom", "kitchen.r")]
        assert robot_b.seen_on("countertop_1", T0, T0.replace(hour=T0.hour + 1))[0].instance == "mug_2"
